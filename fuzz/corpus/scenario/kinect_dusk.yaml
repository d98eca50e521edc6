# The Kinect paper's rig at dusk on a field trail: two Kinect-style RGB-D
# cameras 1.2 m up, yawed 30 degrees out, tilted 45 degrees down. The sun
# is 4 degrees up and weak: depth survives in shade and where the low sun
# grazes, and the colour camera runs at high gain (noisier). The Kinect paper's
# tracker steers on the pair: colour, height and normal maps, the cues
# weighed by how much depth and how much well-exposed colour there is.
name: kinect_dusk
seed: 11
world:
  season: summer
  sections:
    - {type: field, length_m: 200}
  trail:
    length_m: 200
light:
  sun_azimuth_deg: 260
  sun_elevation_deg: 4
  sun_intensity: 0.25
  sky_intensity: 0.12
camera:
  width: 320
  height: 240
kinects:
  - {side: left}
  - {side: right}
tracker:
  kind: kinect
