# The end of one of Rasmussen et al. 2011's winter runs: a fallen branch across the trail
# 0.3 m up, below the SICK scan plane (0.5 m), a split log beside it, and a
# log across the trail farther on. The camera-only tracker does not see
# obstacles: the run ends in a collision, and report.json names what with.
name: fallen_branch
seed: 4
world:
  season: winter
  sections:
    - {type: forest, length_m: 150}
  trail:
    length_m: 150
    sharp_turns_per_km: 0
  obstacles:
    - {type: split_log, s_m: 16, lateral_m: -1.4, yaw_deg: 5}
    - {type: branch, s_m: 16}
    - {type: log, s_m: 60, scale: 1.3}
camera:
  width: 320
  height: 240
