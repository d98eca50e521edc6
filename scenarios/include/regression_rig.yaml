# The rig every regression scenario shares (scenarios/regression/*.yaml
# include it and override what they are about): the robot of Rasmussen et al. 2009,
# a forward 320x240 camera at 10 Hz tracked at 80x60 by the triangle
# tracker, a SICK LMS 291 and a Hokuyo URG-04LX, at walking pace. Each run
# goes with restarts (as the papers' live runs) to the end of a trail at
# least 300 m long, so it measures both the distance to the first failure
# and the interventions per km over the whole trail.
name: regression_rig
seed: 1
world:
  season: summer
  sections:
    - {type: field, length_m: 320}
  trail:
    length_m: 320
camera:
  width: 320
  height: 240
  hfov_deg: 60
  pitch_deg: 18
  rate_hz: 10
lidars:
  - {model: sick_lms291}
  - {model: hokuyo_urg04lx}
tracker:
  processing_size: [80, 60]
  particles: 100
  confidence_threshold: 0.6
planner:
  speed_mps: 0.75
run:
  physics_rate_hz: 200
  max_time_s: 900
  overlay_every_s: 30
  mode: restarts
