# Fig. 6 of the paper as its runs ran it: the hybrid "Solve T-Maze" controller, one evolved behaviour arbitrator
# (4 IR + 2 light inputs, one output per child) over JBotEvolver's three preprogrammed behaviours, under the
# paper's rules (collisions end samples, JBotEvolver's sensors and behaviours: the defaults, docs/simulator.md,
# docs/controller.md) and at the paper's scale.  The settings are those of JBotEvolver's
# conf_examples/solve_maze_preprogrammed.conf (eb1d9fc): MoveForwardBehavior as Follow Wall, TurnLeftBehavior
# and TurnRightBehavior with lock=1, 10 hidden neurons, 1000 steps, 100 genomes x 50 samples, 300 generations,
# post-evaluation 100 samples per light combination.  examples/tmaze-hybrid is this tree with hevo 0.1's
# behaviours and sensors.
#
# Regenerate the results (trained/): hevo evolve examples/tmaze-fig6/tree.yaml   (resumes where it stopped;
# run directories in work/, committed beside this file while the evolution is in progress)
tree: tmaze-fig6
root: solve-maze
results: trained
work: work
defaults:
  evolution: {runs: 10, population: 100, samples: 50}
  posteval: {samples: 100}
nodes:
  solve-maze:
    kind: evolved-arbitrator
    task: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    hidden: 10
    children: [follow-wall, turn-left, turn-right]
    steps: 1000
    evolution: {generations: 300}
  follow-wall:
    kind: preprogrammed
    behaviour: follow-wall
  turn-left:
    kind: preprogrammed
    behaviour: turn-left
  turn-right:
    kind: preprogrammed
    behaviour: turn-right
