# "Turn Left" behaviour primitive (paper §5.2.2): ten small mazes (leftturn0..9), some with hard starts.
name: turn-left
task: turn-left
inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
hidden: 10
steps: 300
evolution:
  generations: 200
