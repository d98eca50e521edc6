# Rasmussen et al. 2011's late-winter runs: dormant, low-contrast vegetation (beech keeps
# its dry brown leaves, grass is straw) and leaf fall over the forest trail,
# through mixed woods into forest.
name: winter_forest
seed: 3
world:
  season: winter
  sections:
    - {type: mixed, length_m: 150}
    - {type: forest, length_m: 250}
  trail:
    length_m: 400
light:
  sun_elevation_deg: 25
  sky_intensity: 0.6
camera:
  width: 320
  height: 240
