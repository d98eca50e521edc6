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
# Expected of the current trackers, with a margin (measured on this build:
# 181.3 m to the first failure, 303.0 m on its own in all, 9.9 interventions
# per km, median overlap 0.929; on the build before, whose ground's grain
# stopped at 2.5 cm: 181.4 m, 303.0 m, 9.9, 0.928).
expect:
  autonomous_distance_m: {min: 145}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 18}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
