# The monolithic "Solve Maze" network (paper §5.2.2): one CTRNN for the whole double T-maze.
# 4 IR + 2 light-flash inputs, 10 hidden, 2 wheels: a 6-10-2 CTRNN of 202 genes.
name: solve-maze
task: solve-maze
inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
hidden: 10
steps: 1000
evolution:
  generations: 500
