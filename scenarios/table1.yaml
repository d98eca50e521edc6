# Rasmussen et al. 2011's Table I course: its WCC loop's three sections in their order
# (field 0.6 km, mixed 0.4 km, forest 0.7 km there), here 120 m, 90 m and
# 130 m of them, late summer. `trailbed eval scenarios/table1.yaml` drives
# it by the truth and scores the arc tracker's three cue sets per section;
# `trailbed run` lets the arc tracker steer it on the left fisheye.
name: table1
seed: 7
world:
  season: summer
  sections:
    - {type: field, length_m: 120}
    - {type: mixed, length_m: 90}
    - {type: forest, length_m: 130}
  trail:
    length_m: 340
fisheye:
  enabled: true
tracker:
  kind: arc
