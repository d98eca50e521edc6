# Rasmussen et al. 2011's live runs: late winter on the WCC loop, field ->
# mixed -> forest, the arc tracker steering on the omnidirectional rig with
# the SICK LMS 291 and the Hokuyo URG-04LX; about 810 m autonomous in 8
# segments (longest 120, 130 and 310 m), one stop for a fallen branch below
# the SICK's scan plane. The same course here at 900 m (the paper's sections
# 0.6 / 0.4 / 0.7 km, shortened in their order), in restarts mode, with a
# branch 0.3 m up across the trail near the forest's end. From the course
# (table1.yaml): tall grass at the mixed wood's trail edges, and the arc
# tracker's width limit at the WCC trails' 2 m.
include: ../table1.yaml
name: wcc_winter
seed: 11
world:
  season: winter
  # "Dormant vegetation along the field and mixed sections and significant
  # leaf-fall on the forest section": the broadleaf crowns and bushes bare,
  # masses of twigs with the sky through them (world.appearance.bare_twigs).
  appearance: {crown_openness: 0.6}
  sections:
    - {type: field, length_m: 300}
    - {type: mixed, length_m: 220}
    - {type: forest, length_m: 380}
  trail:
    length_m: 900
  obstacles:
    - {type: branch, s_m: 860}
light: {sun_elevation_deg: 25, sky_intensity: 0.6}
lidars:
  - {model: sick_lms291}
  - {model: hokuyo_urg04lx}
run:
  mode: restarts
  max_time_s: 2400
  overlay_every_s: 60
population: {worlds: 3, first_seed: 11}
