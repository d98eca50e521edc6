# A park trail with a 60 m wooden bridge over a gully (Rasmussen et al. 2011's park).
include: ../include/regression_rig.yaml
seed: 26
world:
  sections: [{type: park, length_m: 320}]
  trail: {sharp_turns_per_km: 0}
  bridge: {length_m: 60}
light: {sun_azimuth_deg: 250, sun_elevation_deg: 30}
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
