# The colour follower (colour_follower.cpp) steering the default rig's
# forward camera on a field trail, built out of tree (CMakeLists.txt) into
# build-mine/ beside this file.
name: colour_follower
seed: 3
world:
  sections: [{type: field, length_m: 120}]
  trail: {length_m: 120}
camera: {width: 320, height: 240}
robot_software:
  plugin: build-mine/libcolour_follower.so
  config: {speed_mps: 0.75, lookahead_m: 3.0, colour_tolerance: 2.5}
run: {mode: restarts, max_time_s: 300, overlay_every_s: 0}
