# A forest trail covered in leaf litter: the tread's colour close to the
# forest floor's, the low-contrast case of Rasmussen et al. 2009.
include: ../include/regression_rig.yaml
seed: 31
world:
  sections: [{type: forest, length_m: 320, material: leaf_litter}]
light: {sun_azimuth_deg: 180, sun_elevation_deg: 35}
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
