# Late winter (Rasmussen et al. 2009's 810 m runs): dormant vegetation, snow on the
# tread, a mixed stretch into forest under a low sun.
include: ../include/regression_rig.yaml
seed: 24
world:
  season: winter
  sections:
    - {type: mixed, length_m: 140}
    - {type: forest, length_m: 200}
  trail: {length_m: 340}
light: {sun_elevation_deg: 25, sky_intensity: 0.6}
# Expected of the current trackers, with a margin (measured on this build:
# 11.7 m to the first failure, 245.0 m on its own in all, 171.4
# interventions per km, median overlap 0.823; on the build before, whose
# ground's grain stopped at 2.5 cm: 11.9 m, 271.0 m, 107.0, 0.813). The
# finer, stronger grain of this build cost the tracker here most: 42
# interventions where it had 29, on the season's low-contrast tread.
expect:
  autonomous_distance_m: {min: 5}
  total_autonomous_distance_m: {min: 220}
  interventions_per_km: {max: 261}
  median_overlap: {min: 0.75}
  failure_reason: [end_of_trail]
