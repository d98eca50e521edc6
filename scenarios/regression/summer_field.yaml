# Late summer, a packed-dirt trail across a meadow, mid-morning sun: the
# easy case every tracker must keep passing.
include: ../include/regression_rig.yaml
seed: 21
world:
  sections: [{type: field, length_m: 320, material: dirt}]
light: {sun_azimuth_deg: 135, sun_elevation_deg: 45}
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
