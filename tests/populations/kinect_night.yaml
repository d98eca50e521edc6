# The Kinect tracker at night on a 70 m field trail, steering on structure
# under the headlights, over a population of seventeen worlds
# (`./bed test -L population`). Measured on the build that added it
# (`trailbed suite` of this file): 10 of 17 worlds reach the end (0.59, Wilson
# 95 % interval 0.36-0.78); the others leave the trail at 1.5-38 m, three of
# them within the first 5 m. The threshold is that interval's lower end: a
# build whose tracker does as well passes with about 99 % probability.
include: ../../scenarios/kinect_dusk.yaml
name: kinect_night
world:
  sections: [{type: field, length_m: 70}]
  trail: {length_m: 70, border_roughness_m: 0.05}
light:
  sun_azimuth_deg: 135
  sun_elevation_deg: 45
  sun_intensity: 1
  sky_intensity: 0.45
  sky_model: preetham
  solar_time_h: 23
  headlights: true
run: {overlay_every_s: 20}
population: {worlds: 17, first_seed: 1, pass_fraction: 0.35}
expect:
  failure_reason: [end_of_trail]
  autonomous_distance_m: {min: 55}
  median_overlap: {min: 0.6}
  trail_reported_fraction: {min: 0.9}
  kinect_structure_weight_mean: {min: 0.7}
