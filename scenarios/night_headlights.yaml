# The default field trail at night (23:00 solar time, midsummer, 40 N,
# Preetham sky: starlight only) with the robot's headlights on: the camera's
# exposure runs at its limit and the image is noisy; what the beam reaches
# is all the triangle tracker has.
name: night_headlights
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
light:
  sky_model: preetham
  solar_time_h: 23
  day_of_year: 172
  latitude_deg: 40
  headlights: true
camera:
  width: 320
  height: 240
tracker:
  processing_size: [80, 60]
planner:
  speed_mps: 0.75
