# The Python colour follower (colour_follower.py, beside this file)
# steering the forward camera on a field trail, inside the bed's own loop.
name: python_colour_follower
seed: 3
world:
  sections: [{type: field, length_m: 120}]
  trail: {length_m: 120}
camera: {width: 320, height: 240}
robot_software:
  python: colour_follower:ColourFollower
  config: {speed_mps: 0.75, lookahead_m: 3.0, colour_tolerance: 2.5}
run: {mode: restarts, max_time_s: 300, overlay_every_s: 0}
