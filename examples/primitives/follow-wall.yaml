# "Follow Wall" behaviour primitive (paper §5.2.2): corridors of four different widths.
name: follow-wall
task: follow-wall
inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
hidden: 10
steps: 400
evolution:
  generations: 100
