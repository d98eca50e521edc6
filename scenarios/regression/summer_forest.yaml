# A dirt trail under a closed canopy: dappled tree shadows all the way.
include: ../include/regression_rig.yaml
seed: 23
world:
  sections: [{type: forest, length_m: 320, material: dirt}]
light: {sun_azimuth_deg: 160, sun_elevation_deg: 50}
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
