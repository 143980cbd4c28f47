# "Turn Right" behaviour primitive: the mirror images of the Turn Left mazes.
name: turn-right
task: turn-right
inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
hidden: 10
steps: 300
evolution:
  generations: 200
