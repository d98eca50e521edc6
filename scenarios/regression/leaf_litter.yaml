# A forest trail covered in leaf litter: the tread's colour close to the
# forest floor's, the low-contrast case of Rasmussen et al. 2009.
include: ../include/regression_rig.yaml
seed: 31
world:
  sections: [{type: forest, length_m: 320, material: leaf_litter}]
light: {sun_azimuth_deg: 180, sun_elevation_deg: 35}
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 105.1 m to the first failure, 305.0 m on its own in all,
# 2 interventions (6.6 per km), median overlap 0.916.
# Its first failure moves between ~60 m and ~180 m as the images change
# by a few grey levels; the bound allows that.
expect:
  autonomous_distance_m: {min: 80}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 8}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
