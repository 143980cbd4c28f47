# Fig. 6 of the paper: the hybrid "Solve T-Maze" controller. One evolved behaviour arbitrator (4 IR + 2 light
# inputs, one output per child) chooses, every control cycle, among three preprogrammed behaviour primitives;
# both turns lock control until they complete (paper §6).
#
# Regenerate the shipped results (trained/): hevo evolve examples/tmaze-hybrid/tree.yaml --from solve-maze
#
# The shipped set, 10 runs of 300 generations: 94.0 % best, 58.9 % mean and 1 run of 10 at 80 % or more
# (130.3 min); at 200 generations the same runs had reached 89.5 %, 53.3 % and 1 run (101.4 min), and the best
# run was still climbing.  The paper: 93 %, 50 %, 3 runs.  Two more sets of 10 runs of 200 generations (add
# `seed: 1` or `seed: 2` under solve-maze's evolution): seed 1 reached 72.8 % best and 58.3 % mean (93.6 min),
# seed 2 87.3 % best, 58.7 % mean and 2 runs at 80 % or more (89.6 min); both shared the 2 cores part of the
# time.  In all three sets most runs solve three light combinations and miss a fourth: one where the two
# flashes fall on opposite sides (right then left, or left then right), so only their order tells the two
# junctions' turns apart.
tree: tmaze-hybrid
root: solve-maze
results: trained
defaults:
  task_options: {rules: hevo-0.1}  # evolved under hevo 0.1's sensor model: a deviation (docs/simulator.md)
nodes:
  solve-maze:
    kind: evolved-arbitrator
    reset_outputs: true  # evolved when a chosen child's outputs were zeroed: a deviation
    task: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    hidden: 10
    children: [follow-wall, turn-left, turn-right]
    steps: 1000
    evolution:
      generations: 300
  follow-wall:
    kind: preprogrammed
    behaviour: follow-wall
    options: {style: hevo-0.1}  # hevo 0.1's behaviour, not JBotEvolver's: a deviation
  turn-left:
    kind: preprogrammed
    behaviour: turn-left
    options: {style: hevo-0.1}  # hevo 0.1's behaviour, not JBotEvolver's: a deviation
  turn-right:
    kind: preprogrammed
    behaviour: turn-right
    options: {style: hevo-0.1}  # hevo 0.1's behaviour, not JBotEvolver's: a deviation
