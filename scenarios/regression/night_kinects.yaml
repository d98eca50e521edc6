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
# The Kinect tracker steers, on structure mostly (its weighting gives the
# structural cues 0.87 here). Expected of it, with a margin (measured on
# this build: 53.2 m to the first failure, 301.0 m on its own in all, 13.3
# interventions per km (4), longest 103.6 m, median overlap 0.714, structure
# weight 0.875; on the build before, whose ground's grain stopped at 2.5 cm:
# 26.3 m, 307.0 m, 3.3 (1), longest 280.7 m, 0.719, 0.874; the first failure
# has moved between 9.5 m and 53 m with the images; the triangle tracker on
# the forward camera reached the end without a failure, with a median
# overlap of 0.198, some builds ago).
expect:
  autonomous_distance_m: {min: 5}
  total_autonomous_distance_m: {min: 283}
  interventions_per_km: {max: 18}
  median_overlap: {min: 0.66}
  kinect_valid_depth_fraction: {min: 0.75}
  kinect_structure_weight_mean: {min: 0.75}
  failure_reason: [end_of_trail]
