# Rasmussen et al. 2011's Table I data: the arc tracker on the WCC loop's
# field, mixed and forest sections in late summer (436 hand-labelled
# fisheye images). The course of scenarios/table1.yaml on a population of
# worlds, for `trailbed eval` (the per-section overlaps beside Table I's) and
# `trailbed realism` (the fisheye's own frames are not compared there: it
# takes the forward camera).
include: ../table1.yaml
name: wcc_summer
world:
  # The field's trail is a singletrack about 0.35 m wide: Table I's field
  # rows have errors of 5-6 cm in dx and w and 3 degrees of heading, yet
  # overlaps of 0.44-0.58 (A(R1 n R2)^2 / (A(R1) A(R2))); errors that small
  # give such overlaps only on a tread of 0.25-0.4 m (the mixed and forest
  # rows' give 0.8-1.1 m, the trail's own width here). Beside it, the
  # "yellow grass growing beside the trail" that its k-means grouped with
  # the dirt: a verge of dry grass and tall grass, 15 a metre.
  sections:
    - {type: field, length_m: 120, width_m: 0.35}
    - {type: mixed, length_m: 90}
    - {type: forest, length_m: 130}
  vegetation:
    field: {verge_width_m: 0.3, tall_grass_per_m: 15}
    # "Proper forest with relatively sparse understory foliage": a floor of
    # last autumn's leaves with herbs over a third of it (the bed's summer
    # forest floor is all herbs), the leaves reaching 0.3 m onto the tread
    # where feet and wheels do not sweep it, grass at the trail's edges, 2
    # clumps a metre (none by default).
    forest: {leaf_litter_fraction: 0.7, tread_litter_m: 0.3, tall_grass_per_m: 2}
tracker:
  arc:
    # What the authors would set from the trails they knew: a singletrack
    # fits (the tracker's default floor is 0.5 m).
    limits: {w_min: 0.2}
population: {worlds: 5, first_seed: 7}
