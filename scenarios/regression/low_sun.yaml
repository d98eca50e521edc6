# A sun 8 degrees up, straight ahead of the robot for much of the trail:
# glare, long shadows, the camera's auto-exposure fighting the sky.
include: ../include/regression_rig.yaml
seed: 29
world:
  sections: [{type: mixed, length_m: 320, material: dirt}]
light: {sun_azimuth_deg: 90, sun_elevation_deg: 8}
# Expected of the current trackers, with a margin (measured on this build:
# 72.2 m to the first failure, 301.0 m on its own in all, 13.3 interventions
# per km, median overlap 0.899; on the build before, whose ground's grain
# stopped at 2.5 cm: 31.3 m, 299.0 m, 16.7, 0.900). The first failure falls
# at 32 m or at 73 m as the images change by a few levels (31.4 m, 72.1 m,
# 31.3 m and now 72.2 m on the last four builds); the expectation allows
# both.
expect:
  autonomous_distance_m: {min: 25}
  total_autonomous_distance_m: {min: 270}
  interventions_per_km: {max: 29}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
