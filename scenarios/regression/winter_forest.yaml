# Late winter (seed 000's 810 m runs): dormant vegetation, snow on the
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
# 11.9 m to the first failure, 271.0 m on its own in all, 107.0
# interventions per km, median overlap 0.813; on the build before, whose
# near crowns' grain was striped: 12.0 m, 267.0 m, 116.1, 0.807).
expect:
  autonomous_distance_m: {min: 5}
  total_autonomous_distance_m: {min: 250}
  interventions_per_km: {max: 164}
  median_overlap: {min: 0.70}
  failure_reason: [end_of_trail]
