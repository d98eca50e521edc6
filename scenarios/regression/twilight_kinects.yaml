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
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  kinect_valid_depth_fraction: {min: 0.70}
  kinect_structure_weight_mean: {min: 0.3, max: 0.6}
  failure_reason: [end_of_trail]
