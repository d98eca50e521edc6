# Night (seed 002): no sun, starlight sky from the Preetham model, the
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
# Expected of the current trackers, with a margin (measured on this build:
# 309.0 m to the first failure, 309.0 m on its own in all,
# 0.0 interventions per km, median overlap 0.198).
expect:
  autonomous_distance_m: {min: 245}
  total_autonomous_distance_m: {min: 280}
  interventions_per_km: {max: 3}
  median_overlap: {min: 0.10}
  kinect_valid_depth_fraction: {min: 0.75}
  failure_reason: [end_of_trail]
