# Night (the Kinect paper): no sun, starlight sky from the Preetham model, the
# robot's headlights; both Kinects measuring at full valid depth.
include: ../include/regression_rig.yaml
seed: 28
light:
  sky_model: preetham
  solar_time_h: 23
  day_of_year: 172
  latitude_deg: 40
  headlights: true
kinects:
  - {side: left}
  - {side: right}
tracker:
  kind: kinect
# The Kinect tracker steers, on structure mostly.
# Expected of the current trackers with the suite's margins (docs/batch-runs.md);
# measured: 53.2 m to the first failure, 301.0 m on its own in all,
# 4 interventions (13.3 per km), median overlap 0.714, structure
# weight 0.875.
# The first failure has moved between 9.5 m and 53 m with the images.
# (The triangle tracker on the forward camera reaches the end here without a
# failure, but with its triangle mostly off the tread: overlap ~0.2.)
expect:
  autonomous_distance_m: {min: 5}
  total_autonomous_distance_m: {min: 283}
  interventions_per_km: {max: 18}
  median_overlap: {min: 0.66}
  kinect_valid_depth_fraction: {min: 0.75}
  kinect_structure_weight_mean: {min: 0.75}
  failure_reason: [end_of_trail]
