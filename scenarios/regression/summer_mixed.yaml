# A gravel trail between scattered trees and bushes (mixed section).
include: ../include/regression_rig.yaml
seed: 22
world:
  sections: [{type: mixed, length_m: 320, material: gravel}]
light: {sun_azimuth_deg: 200, sun_elevation_deg: 40}
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 24.5 m to the first failure, 277.0 m on its own in all,
# 16 interventions (57.8 per km), median overlap 0.878.
expect:
  autonomous_distance_m: {min: 15}
  total_autonomous_distance_m: {min: 250}
  interventions_per_km: {max: 90}
  median_overlap: {min: 0.80}
  failure_reason: [end_of_trail]
