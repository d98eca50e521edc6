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
  vegetation:
    # "A mixture of dense bushes and shorter trees": between them the
    # trail's edges stand in tall grass (10 clumps a metre; the mixed
    # section's default is 0.5). With it the stereo structure cue finds the
    # mixed wood's trail as often as the paper's did (0.75-0.79 over three
    # worlds against Table I's 0.70; 0.53-0.61 without).
    mixed: {tall_grass_per_m: 10}
fisheye:
  enabled: true
tracker:
  kind: arc
  arc:
    # "Absolute limits are also set on w and kappa based on any knowledge
    # of the trail properties": the WCC trails are singletracks of 0.3-1.2 m
    # (Table I's own errors imply as much), so 2 m, not the tracker's
    # general 4 m (roads and campus paths). With 4 m a cold start after a
    # restart often settled on a 3-4 m region holding the trail and its
    # flanks, and the robot left the tread within 3 m.
    limits: {w_max: 2.0}
