# The paper's NEAT baseline (§5.1): one NEAT network for the whole rescue task, evolved with f_monolithic
# (bonus 1, 3, 5 for leaving the room, finding the teammate and bringing it back, plus a distance gradient to
# the next point), 10 runs x 1000 generations, "the parameter values proposed in" Stanley & Miikkulainen
# (2002): population 150 as theirs, the rest in docs/node-config.md (Algorithms).  The paper's inputs: two
# light sensors, four IR sensors, the robot sensor.  Under the paper's rules (the task's defaults: collisions
# end samples, JBotEvolver's sensors, docs/simulator.md).  The paper used Encog's NEAT, hevo uses neat-python.
#
# The paper reports, as the mean of the runs' best controllers: left the room 77 %, correct maze exit 19 %,
# whole task 0 %.
#
# `hidden` and `neat.max_links` are the capacity of the compiled network, not a size NEAT starts from: it
# starts from 7 inputs linked to 2 outputs and grows.
#
# Regenerate the results (trained/): hevo evolve examples/monolithic-neat/tree.yaml   (resumes where it
# stopped; checkpoints committed beside this file, in work/, while it is in progress)
tree: monolithic-neat
root: monolithic
results: trained
work: work
nodes:
  monolithic:
    kind: evolved-primitive
    task: rescue
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right, near_robot]
    hidden: 64
    evolution:
      algorithm: neat
      neat: {max_links: 1024}
      generations: 1000
      runs: 10
      population: 150
      samples: 50
    posteval: {samples: 100}
