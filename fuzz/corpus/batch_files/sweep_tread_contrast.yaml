0# Autonomous distance against tread/border colour contrast: the tread's
# albedo moved toward the grass beside it (1: dirt's own, 0: none left) on
# the summer field, three seeds a point.
scenario: base.yaml
metric: autonomous_distance_m
seeds: [1, 2, 3]
overrides:
  run: {mode: until_failure}
parameters:
  - {key: world.appearance.tread_contrast, range: [0.1, 1.0], steps: 5}
