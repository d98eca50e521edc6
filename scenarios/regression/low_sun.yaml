# A sun 8 degrees up, straight ahead of the robot for much of the trail:
# glare, long shadows, the camera's auto-exposure fighting the sky.
include: ../include/regression_rig.yaml
seed: 29
world:
  sections: [{type: mixed, length_m: 320, material: dirt}]
light: {sun_azimuth_deg: 90, sun_elevation_deg: 8}
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
