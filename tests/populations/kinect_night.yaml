# The Kinect tracker at night on a 70 m field trail, steering on structure
# under the headlights, over a population of worlds: what
# Loop.TheKinectTrackerSteersAtNightOnStructure checks on a few worlds, here
# on seventeen, most of which must reach the end (`./bed test -L population`).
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
population: {worlds: 17, first_seed: 1, pass_fraction: 0.7}
expect:
  failure_reason: [end_of_trail]
  autonomous_distance_m: {min: 55}
  median_overlap: {min: 0.6}
  trail_reported_fraction: {min: 0.9}
  kinect_structure_weight_mean: {min: 0.7}
