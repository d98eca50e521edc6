# Late winter (Rasmussen et al. 2011's 810 m runs): dormant vegetation, snow on the
# tread, a mixed stretch into forest under a low sun.
include: ../include/regression_rig.yaml
seed: 24
world:
  season: winter
  sections:
    - {type: mixed, length_m: 140}
    - {type: forest, length_m: 200}
  trail: {length_m: 340}
light: {sun_elevation_deg: 25, sky_intensity: 0.6}
# The season's low-contrast tread costs the triangle tracker most here.
# Hard requirements only. How far it drives on its own, how often it needs
# help and how well it tracks are compared over a population of worlds
# with the committed baseline (baselines/regression; docs/batch-runs.md).
expect:
  failure_reason: [end_of_trail]
