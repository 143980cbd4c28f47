# Fig. 6 of the paper: the hybrid "Solve T-Maze" controller. One evolved behaviour arbitrator (4 IR + 2 light
# inputs, one output per child) chooses, every control cycle, among three preprogrammed behaviour primitives;
# both turns lock control until they complete (paper §6).
#
# Regenerate the shipped results (trained/): hevo evolve examples/tmaze-hybrid/tree.yaml --from solve-maze
#
# A second set of 10 runs (add `seed: 1` under solve-maze's evolution) reached 72.8 % best and 58.3 % mean
# (93.6 min, most of it sharing the 2 cores; the shipped set: 89.5 % and 53.3 %).  In both sets most runs solve
# three light combinations and miss a fourth: one where the two flashes fall on opposite sides (right then
# left, or left then right), so only their order tells the two junctions' turns apart.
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
