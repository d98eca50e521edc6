include: base.yaml
name: with_base
world:
  sections: [{type: forest, length_m: 60}]
  obstacles: [{type: rock, s_m: 20, lateral_m: 0.3}]
lidars: [{model: sick_lms291}]
expect:
  autonomous_distance_m: {min: 10}
  failure_reason: [end_of_trail]
