# Dusk (the Kinect paper): the sun 2 degrees up, the camera near its exposure
# limit, both Kinects measuring (their depth is valid again as the sun
# fades).
include: ../include/regression_rig.yaml
seed: 27
light: {sun_azimuth_deg: 260, sun_elevation_deg: 2, sun_intensity: 0.12, sky_intensity: 0.08}
kinects:
  - {side: left}
  - {side: right}
tracker:
  kind: kinect
# The Kinect tracker steers, colour and structure about evenly weighed.
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 309.0 m to the first failure (the end), 309.0 m on its own in all,
# 0 interventions (0.0 per km), median overlap 0.878, structure
# weight 0.428.
expect:
  autonomous_distance_m: {min: 245}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 3}
  median_overlap: {min: 0.82}
  kinect_valid_depth_fraction: {min: 0.70}
  kinect_structure_weight_mean: {min: 0.3, max: 0.6}
  failure_reason: [end_of_trail]
