# An asphalt path between campus lawns and trees in a low afternoon sun:
# long, hard tree shadows across the tread.
include: ../include/regression_rig.yaml
seed: 25
world:
  sections: [{type: campus, length_m: 320, material: asphalt}]
light: {sun_azimuth_deg: 240, sun_elevation_deg: 20}
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
