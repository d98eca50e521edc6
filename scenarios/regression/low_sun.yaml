# A sun 8 degrees up, straight ahead of the robot for much of the trail:
# glare, long shadows, the camera's auto-exposure fighting the sky.
include: ../include/regression_rig.yaml
seed: 29
world:
  sections: [{type: mixed, length_m: 320, material: dirt}]
light: {sun_azimuth_deg: 90, sun_elevation_deg: 8}
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 72.2 m to the first failure, 301.0 m on its own in all,
# 4 interventions (13.3 per km), median overlap 0.899.
# The first failure falls at ~31 m or at ~72 m as the images change by a
# few grey levels; the bound allows both.
expect:
  autonomous_distance_m: {min: 25}
  total_autonomous_distance_m: {min: 270}
  interventions_per_km: {max: 29}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
