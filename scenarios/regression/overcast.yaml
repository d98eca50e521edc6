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
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 181.3 m to the first failure, 303.0 m on its own in all,
# 3 interventions (9.9 per km), median overlap 0.929.
expect:
  autonomous_distance_m: {min: 145}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 18}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
