# Late summer, a packed-dirt trail across a meadow, mid-morning sun: the
# easy case every tracker must keep passing.
include: ../include/regression_rig.yaml
seed: 21
world:
  sections: [{type: field, length_m: 320, material: dirt}]
light: {sun_azimuth_deg: 135, sun_elevation_deg: 45}
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 309.0 m to the first failure (the end), 309.0 m on its own in all,
# 0 interventions (0.0 per km), median overlap 0.918.
expect:
  autonomous_distance_m: {min: 245}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 3}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
