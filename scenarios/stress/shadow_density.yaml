# Autonomous distance against shadow density: trees per hectare in a mixed
# section under a 40-degree sun (each tree's crown shades the tread), three
# seeds a point. `trailbed sweep scenarios/stress/shadow_density.yaml -j 2`
scenario: ../regression/summer_mixed.yaml
metric: autonomous_distance_m
seeds: [1, 2, 3]
overrides:
  run: {mode: until_failure}
parameters:
  - {key: world.vegetation.mixed.trees_per_ha, values: [0, 60, 120, 240, 480]}
