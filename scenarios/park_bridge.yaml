# Rasmussen et al. 2011's park site: a ~240 m gravel path with a 60 m wooden bridge in
# the middle, late in the day, full sun on one side and the shade of woods
# on the other (the woods past the bridge grow as densely as a forest).
name: park_bridge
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
