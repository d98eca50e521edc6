# An asphalt path between campus lawns and trees in a low afternoon sun:
# long, hard tree shadows across the tread.
include: ../include/regression_rig.yaml
seed: 25
world:
  sections: [{type: campus, length_m: 320, material: asphalt}]
light: {sun_azimuth_deg: 240, sun_elevation_deg: 20}
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 309.0 m to the first failure (the end), 309.0 m on its own in all,
# 0 interventions (0.0 per km), median overlap 0.919.
expect:
  autonomous_distance_m: {min: 245}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 3}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
