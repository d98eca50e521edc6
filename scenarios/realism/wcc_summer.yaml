# Rasmussen et al. 2011's Table I data: the arc tracker on the WCC loop's
# field, mixed and forest sections in late summer (436 hand-labelled
# fisheye images). The course of scenarios/table1.yaml on a population of
# worlds, for `trailbed eval` (the per-section overlaps beside Table I's) and
# `trailbed realism` (the fisheye's own frames are not compared there: it
# takes the forward camera).
include: ../table1.yaml
name: wcc_summer
population: {worlds: 5, first_seed: 7}
