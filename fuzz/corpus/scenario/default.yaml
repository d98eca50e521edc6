# The default scenario: a 250 m summer field trail of packed dirt through
# grass under a mid-morning sun, driven by the triangle tracker at
# the paper's walking pace. `trailbed run` with no argument runs this file
# (embedded in the binary at build time).
name: default
seed: 1
world:
  season: summer
  sections:
    - {type: field, length_m: 250}
  trail:
    length_m: 250
    width_mean_m: 1.2
    width_min_m: 0.8
    width_max_m: 1.6
    curvature_max_per_m: 0.06
  terrain:
    undulation_amplitude_m: 1.2
    undulation_wavelength_m: 80
light:
  sun_azimuth_deg: 135
  sun_elevation_deg: 45
# 320x240, the size Rasmussen et al. 2009 evaluated its tracker on (downsampled to its
# 80x60 processing size, as here); the camera's default is 640x480.
camera:
  width: 320
  height: 240
  hfov_deg: 60
  pitch_deg: 18
  rate_hz: 10
# Rasmussen et al. 2009's laser scanners: a SICK LMS 291 sweeping horizontally 0.5 m up
# and a Hokuyo URG-04LX sweeping the ground ahead (sagittal).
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
