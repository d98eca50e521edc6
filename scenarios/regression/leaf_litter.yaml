# A forest trail covered in leaf litter: the tread's colour close to the
# forest floor's, the low-contrast case of Rasmussen et al. 2009.
include: ../include/regression_rig.yaml
seed: 31
world:
  sections: [{type: forest, length_m: 320, material: leaf_litter}]
light: {sun_azimuth_deg: 180, sun_elevation_deg: 35}
# Expected of the current trackers, with a margin (measured on this build:
# 105.1 m to the first failure, 305.0 m on its own in all, 6.6 interventions
# per km, median overlap 0.916; on the build before, whose ground's grain
# stopped at 2.5 cm: 183.1 m, 307.0 m, 3.3, 0.915). Its first failure moves
# between 60 m and 183 m with the images (60.5 m, 183.1 m and now 105.1 m on
# the last three builds).
expect:
  autonomous_distance_m: {min: 80}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 8}
  median_overlap: {min: 0.85}
  failure_reason: [end_of_trail]
