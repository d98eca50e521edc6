# A forest trail covered in leaf litter: the tread's colour close to the
# forest floor's, the low-contrast case of seed 000.
include: ../include/regression_rig.yaml
seed: 31
world:
  sections: [{type: forest, length_m: 320, material: leaf_litter}]
light: {sun_azimuth_deg: 180, sun_elevation_deg: 35}
# Expected of the current trackers, with a margin (measured on this build:
# 183.1 m to the first failure, 307.0 m on its own in all, 3.3 interventions
# per km, median overlap 0.915; on the build before, whose near crowns'
# grain was striped: 183.1 m, 307.0 m, 3.3, 0.914; on the one before that,
# whose grain came from array layers: 60.5 m).
expect:
  autonomous_distance_m: {min: 145}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 8}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
