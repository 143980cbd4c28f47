# The monolithic baseline of paper §5.1: one 7-10-2 CTRNN for the whole rescue task, evolved with the
# functional incremental fitness f_monolithic (bonus 1, 3, 5 for leaving the room, finding the teammate and
# bringing it back, plus a distance gradient towards the next point).
#
# Budget: the reduced scale of examples/rescue's reduced nodes (4 runs x 60 genomes x 20 samples), 600
# generations of 3000-cycle samples: 8.64e9 simulated control cycles at most, 5.50e9 simulated.  The shipped
# rescue tree's budget is 7.28e10 at most (runs x generations x genomes x samples x cycles, summed over its
# evolved nodes; docs/reproduction.md sets the two side by side), 0.12x; of it, its main arbitrator simulated
# 1.55e10 and Solve Maze (rescue) 1.51e9.  The same 4 runs at 110 generations (1.58e9 at most, 24.9 min): 25.0 %
# best, 23.2 % mean; at 300 (4.32e9, 46.2 min): 25.0 %, 19.9 %; at 600 (76.5 min): 43.0 % best (one run; the
# other three 22-25 %), 28.2 % mean.  Raising `generations` extends the runs.
# Regenerate the shipped result (trained/): hevo evolve examples/monolithic/tree.yaml --from monolithic
tree: monolithic
root: monolithic
results: trained
defaults:
  evolution: {runs: 4, population: 60, samples: 20}
  task_options: {rules: hevo-0.1}  # evolved under hevo 0.1's sensor model: a deviation (docs/simulator.md)
  posteval: {samples: 50}
nodes:
  monolithic:
    kind: evolved-primitive
    task: rescue
    task_options: {end_on_collision: false}  # evolved before collisions ended samples: a deviation
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right, near_robot]
    hidden: 10
    evolution: {generations: 600}
