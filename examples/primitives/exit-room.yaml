# "Exit Room" behaviour primitive (paper §5.2.1): a 100-120 cm room with 2-3 boxes and one narrow exit.
name: exit-room
task: exit-room
inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
hidden: 10
steps: 1000
task_options:
  side: [1.0, 1.2]
  box_side: [0.05, 0.2]
  exit_width: 0.2
evolution:
  generations: 200
