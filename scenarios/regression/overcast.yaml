# Full overcast (Preetham sky, cloud cover 1): no direct sun, no shadows,
# flat low-contrast light on a gravel trail.
include: ../include/regression_rig.yaml
seed: 30
world:
  sections: [{type: field, length_m: 320, material: gravel}]
light:
  sky_model: preetham
  solar_time_h: 14
  cloud_cover: 1.0
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
