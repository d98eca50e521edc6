# A sun 8 degrees up, straight ahead of the robot for much of the trail:
# glare, long shadows, the camera's auto-exposure fighting the sky.
include: ../include/regression_rig.yaml
seed: 29
world:
  sections: [{type: mixed, length_m: 320, material: dirt}]
light: {sun_azimuth_deg: 90, sun_elevation_deg: 8}
# Expected of the current trackers, with a margin (measured on this build:
# 31.3 m to the first failure, 299.0 m on its own in all, 16.7 interventions
# per km, median overlap 0.900; on the build before, whose near crowns'
# grain was striped: 72.1 m, 299.0 m, 16.7, 0.902; on the one before that,
# whose grain came from array layers: 31.4 m, 297.0 m, 20.2, 0.899). The
# first failure falls at 32 m or at 73 m (where this build's second segment
# ends) as the images change by a few levels; the expectation allows both.
expect:
  autonomous_distance_m: {min: 25}
  total_autonomous_distance_m: {min: 270}
  interventions_per_km: {max: 29}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
