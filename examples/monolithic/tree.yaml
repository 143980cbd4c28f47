# The monolithic baseline of paper §5.1: one 7-10-2 CTRNN for the whole rescue task, evolved with the
# functional incremental fitness f_monolithic (bonus 1, 3, 5 for leaving the room, finding the teammate and
# bringing it back, plus a distance gradient towards the next point).
#
# Budget: the same scale as examples/rescue and the same number of simulated control cycles at most as all
# seven rescue nodes together (sum over nodes of runs x generations x genomes x samples x cycles per sample
# = 1.59e9): 110 generations of 3000-cycle samples.
# Regenerate the shipped result (trained/): hevo evolve examples/monolithic/tree.yaml --from monolithic
tree: monolithic
root: monolithic
results: trained
defaults:
  evolution: {runs: 4, population: 60, samples: 20}
  posteval: {samples: 50}
nodes:
  monolithic:
    kind: evolved-primitive
    task: rescue
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right, near_robot]
    hidden: 10
    evolution: {generations: 110}
