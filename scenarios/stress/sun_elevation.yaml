# Autonomous distance against the sun's elevation in the forest (long
# shadows and glare at a low sun, dappled shade at a high one).
scenario: ../regression/summer_forest.yaml
metric: autonomous_distance_m
seeds: [1, 2, 3]
overrides:
  run: {mode: until_failure}
parameters:
  - {key: light.sun_elevation_deg, values: [3, 8, 15, 30, 50, 70]}
