# The Freiburg Forest photographs' conditions (Valada et al., ISER 2016: a
# robot's Bumblebee2 camera on the forest and field trails around Freiburg,
# late winter and spring, mostly sun with clouds), for `trailbed realism`
# against them: a near-level camera about a metre up (the photographs'
# horizon lies about 4 degrees above their centre), their 880x487 crop of a
# 66-degree lens (58 degrees across), field and hedge trails into the
# forest, a March afternoon at Freiburg's latitude. Other world seeds of
# this file stand for the same photographs.
seed: 101
world:
  season: winter
  # Late-winter beech and birch crowns, mostly bare: the sky shows through.
  appearance: {crown_openness: 0.6}
  sections:
    - {type: field, length_m: 60}
    - {type: mixed, length_m: 60}
    - {type: forest, length_m: 40}
  trail: {length_m: 160}
light:
  sky_model: preetham
  solar_time_h: 14.5
  day_of_year: 80
  latitude_deg: 48
  cloud_cover: 0.4
camera:
  width: 640
  height: 354
  hfov_deg: 58
  position_m: [0.45, 0, 1.0]
  pitch_deg: 4
population: {worlds: 6, first_seed: 101}
