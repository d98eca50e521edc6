# The Kinects' valid depth against ambient light: the sun's irradiance from
# none to a clear noon's (the Kinect paper: sunlight washes the projector's pattern
# out), at twilight's sun position, two seeds a point.
scenario: ../regression/twilight_kinects.yaml
metric: kinect_valid_depth_fraction
seeds: [1, 2]
overrides:
  world: {trail: {length_m: 60}, sections: [{type: field, length_m: 60}]}
  run: {mode: until_failure}
parameters:
  - {key: light.sun_intensity, values: [0, 0.05, 0.2, 0.5, 1.0]}
