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
# 11.9 m to the first failure, 269.0 m on its own in all,
# 111.5 interventions per km, median overlap 0.802).
expect:
  autonomous_distance_m: {min: 5}
  total_autonomous_distance_m: {min: 240}
  interventions_per_km: {max: 171}
  median_overlap: {min: 0.75}
  failure_reason: [end_of_trail]
