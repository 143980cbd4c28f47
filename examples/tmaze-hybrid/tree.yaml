# Fig. 6 of the paper: the hybrid "Solve T-Maze" controller. One evolved behaviour arbitrator (4 IR + 2 light
# inputs, one output per child) chooses, every control cycle, among three preprogrammed behaviour primitives;
# both turns lock control until they complete (paper §6).
#
# Regenerate the shipped results (trained/): hevo evolve examples/tmaze-hybrid/tree.yaml --from solve-maze
tree: tmaze-hybrid
root: solve-maze
results: trained
nodes:
  solve-maze:
    kind: evolved-arbitrator
    task: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    hidden: 10
    children: [follow-wall, turn-left, turn-right]
    steps: 1000
    evolution:
      generations: 200
  follow-wall:
    kind: preprogrammed
    behaviour: follow-wall
  turn-left:
    kind: preprogrammed
    behaviour: turn-left
  turn-right:
    kind: preprogrammed
    behaviour: turn-right
