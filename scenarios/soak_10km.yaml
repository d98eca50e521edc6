# A 10 km trail of random field, mixed and forest sections, driven in
# restarts mode to its end: the soak (`./bed soak`) watches the memory of a
# run this long stay flat and its trace stay finite.
name: soak_10km
seed: 13
world:
  season: summer
  section_length_mean_m: 150
  trail:
    length_m: 10000
  terrain:
    margin_m: 30
    # A coarser ground grid than the default 0.25 m: the grid covers the
    # trail's bounding box, which for 10 km exceeds the 200 million cells a
    # world may have at 0.25 m (docs/reliability.md).
    cell_size_m: 0.4
camera:
  width: 320
  height: 240
planner:
  speed_mps: 0.75
run:
  mode: restarts
  # About 27 interventions a km here: room for the whole 10 km.
  max_interventions: 1000
  max_time_s: 20000
  overlay_every_s: 0
