# Rasmussen et al. 2011's whole sensor rig on its park path: the downward fisheye stereo
# pair (185-degree equidistant lenses, 1.15 m up, 0.2 m apart, 640x480 at
# 10 Hz), the SICK LMS 291 and the Hokuyo URG-04LX, beside the forward
# camera the triangle tracker would steer with. The arc tracker
# steers here (tracker.kind: arc): its frames are the left fisheye's
# pictures, so the forward camera is not rendered.
name: omni_rig
seed: 5
world:
  season: summer
  sections:
    - {type: park, length_m: 240}
  trail:
    length_m: 240
    sharp_turns_per_km: 0
  bridge:
    length_m: 60
light:
  sun_azimuth_deg: 250
  sun_elevation_deg: 18
camera:
  width: 320
  height: 240
fisheye:
  enabled: true
  rate_hz: 10
lidars:
  - {model: sick_lms291}
  - {model: hokuyo_urg04lx}
tracker:
  kind: arc
