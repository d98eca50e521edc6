# The Freiburg Forest photographs' conditions (Valada et al., ISER 2016: a
# robot's Bumblebee2 camera on the forest and field trails around Freiburg,
# late winter and spring, mostly sun with clouds), for `trailbed realism`
# against them: a near-level camera about a metre up (the photographs'
# horizon lies about 4 degrees above their centre), their 880x487 crop of a
# 66-degree lens (58 degrees across), a March afternoon at Freiburg's
# latitude. Their trails run through open farmland along a hedge or a
# wood's edge (one side closed, the other open field and sky): a long field
# section with hedges, then a wood's edge. None of the 200 dev photographs
# is under a closed canopy (every one shows sky, the least 7.7 % of the
# picture), so the trail does not enter a forest; their trees are bare
# broadleaf ones (a conifer in one of 48 looked through). Other world
# seeds of this file stand for the same photographs.
seed: 101
world:
  # Early spring as in most of the photographs: last year's olive grass with
  # new green coming through, broadleaf trees and hedges bare (masses of
  # twigs, world.appearance.bare_twigs; the sky shows through their crowns),
  # last autumn's leaves in the wood; sandy farm tracks.
  season: spring
  appearance: {crown_openness: 0.6}
  vegetation:
    # A narrow strip of dry grass along the tracks and the lawn up to it, as
    # in the photographs (mown in March: no tall clumps at the tread's edge).
    field: {hedge_fraction: 0.8, verge_width_m: 0.2, tall_grass_per_m: 0, conifer_fraction: 0.05}
    mixed: {hedge_fraction: 0.7, verge_width_m: 0.2, tall_grass_per_m: 0, conifer_fraction: 0.05}
  sections:
    - {type: field, length_m: 150, material: sand}
    - {type: mixed, length_m: 90, material: sand}
  trail: {length_m: 240}
light:
  sky_model: preetham
  solar_time_h: 14.5
  day_of_year: 80
  latitude_deg: 48
  # Broken cloud, sunlit: brighter than the ground the camera meters for.
  cloud_cover: 0.4
camera:
  width: 640
  height: 354
  hfov_deg: 58
  position_m: [0.45, 0, 1.0]
  pitch_deg: 4
  # The photographs' lower two thirds are three times as red as blue (linear,
  # median of the 194; quartiles 2.2-4.4): the white balance aims there, not
  # at the bed's greener noon scenes (docs/validation.md, the ground's colour).
  effects: {white_balance_aim: 3.0}
population: {worlds: 6, first_seed: 101}
