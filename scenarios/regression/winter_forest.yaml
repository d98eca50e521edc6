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
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 11.7 m to the first failure, 245.0 m on its own in all,
# 42 interventions (171.4 per km), median overlap 0.823.
# The season's low-contrast tread costs the triangle tracker most here.
expect:
  autonomous_distance_m: {min: 5}
  total_autonomous_distance_m: {min: 220}
  interventions_per_km: {max: 261}
  median_overlap: {min: 0.75}
  failure_reason: [end_of_trail]
