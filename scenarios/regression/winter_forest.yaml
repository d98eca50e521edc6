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
# 12.0 m to the first failure, 261.0 m on its own in all, 130.3
# interventions per km, median overlap 0.817; on the build before, whose
# grain came from a mipmapped texture: 7.4 m, 273.0 m, 102.6, 0.794).
expect:
  autonomous_distance_m: {min: 5}
  total_autonomous_distance_m: {min: 250}
  interventions_per_km: {max: 164}
  median_overlap: {min: 0.70}
  failure_reason: [end_of_trail]
