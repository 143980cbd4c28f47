# The monolithic baseline of paper §5.1: one 7-10-2 CTRNN for the whole rescue task, evolved with the
# functional incremental fitness f_monolithic (bonus 1, 3, 5 for leaving the room, finding the teammate and
# bringing it back, plus a distance gradient towards the next point).
#
# Budget: the reduced scale of examples/rescue's reduced nodes (4 runs x 60 genomes x 20 samples), 110
# generations of 3000-cycle samples: 1.58e9 simulated control cycles at most, as many as the whole rescue tree had
# at that scale; docs/reproduction.md sets it against the shipped rescue tree's budget (runs x generations x
# genomes x samples x cycles, summed over its evolved nodes).  Raising `generations` extends the runs.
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
