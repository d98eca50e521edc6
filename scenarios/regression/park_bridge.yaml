# A park trail with a 60 m wooden bridge over a gully (Rasmussen et al. 2011's park).
include: ../include/regression_rig.yaml
seed: 26
world:
  sections: [{type: park, length_m: 320}]
  trail: {sharp_turns_per_km: 0}
  bridge: {length_m: 60}
light: {sun_azimuth_deg: 250, sun_elevation_deg: 30}
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 36.2 m to the first failure, 299.0 m on its own in all,
# 5 interventions (16.7 per km), median overlap 0.906.
expect:
  autonomous_distance_m: {min: 30}
  total_autonomous_distance_m: {min: 270}
  interventions_per_km: {max: 29}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
