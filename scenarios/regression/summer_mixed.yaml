# A gravel trail between scattered trees and bushes (mixed section).
include: ../include/regression_rig.yaml
seed: 22
world:
  sections: [{type: mixed, length_m: 320, material: gravel}]
light: {sun_azimuth_deg: 200, sun_elevation_deg: 40}
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
