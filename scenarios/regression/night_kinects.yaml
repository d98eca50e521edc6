# Night (the Kinect paper): no sun, starlight sky from the Preetham model, the
# robot's headlights; both Kinects measuring at full valid depth.
include: ../include/regression_rig.yaml
seed: 28
light:
  sky_model: preetham
  solar_time_h: 23
  day_of_year: 172
  latitude_deg: 40
  headlights: true
kinects:
  - {side: left}
  - {side: right}
tracker:
  kind: kinect
# The Kinect tracker steers, on structure mostly (the triangle tracker on the
# forward camera would reach the end with its triangle mostly off the tread).
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  kinect_valid_depth_fraction: {min: 0.75}
  kinect_structure_weight_mean: {min: 0.75}
  failure_reason: [end_of_trail]
