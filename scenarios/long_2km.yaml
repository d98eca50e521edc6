# A 2 km trail through a random sequence of field, mixed and forest
# sections (mean 120 m each), late summer: for long runs and for the
# generator's and renderer's size limits.
name: long_2km
seed: 11
world:
  season: summer
  section_length_mean_m: 120
  trail:
    length_m: 2000
  terrain:
    margin_m: 30
camera:
  width: 320
  height: 240
planner:
  speed_mps: 0.75
run:
  max_time_s: 3600
