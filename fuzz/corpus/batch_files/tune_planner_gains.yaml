1# Tunes the triangle planner's look-ahead and speed and the tracker's
# confidence threshold for distance to the first failure on the two
# regression scenarios where it fails soonest, two seeds each.
# `trailbed tune scenarios/tuning/planner_gains.yaml -j 2`
scenarios: [base.yaml]
seeds: [1, 2]
objective: autonomous_distance_m
algorithm: bobyqa
max_evaluations: 15
overrides:
  run: {mode: until_failure}
parameters:
  - {key: planner.lookahead_m, start: 2.5, min: 1.0, max: 6.0}
  - {key: planner.speed_mps, start: 0.75, min: 0.4, max: 1.2}
  - {key: tracker.confidence_threshold, start: 0.6, min: 0.4, max: 0.75}
