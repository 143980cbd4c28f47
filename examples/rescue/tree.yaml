# Fig. 4 of the paper: the hierarchical rescue controller — three evolved behaviour arbitrators over four
# evolved behaviour primitives. Children are evolved before parents; the main arbitrator uses the derived
# fitness (paper §5.2.3): in the room "Exit Room" is the valid choice, in the maze "Solve Maze", once the
# teammate is found "Return to Room".
#
# Scale: every evolved node but Exit Room at the paper's 10 runs x 100 genomes x 50 samples, with more
# generations where they kept improving; Exit Room at the reduced `defaults`.
# Solve Maze (rescue) is Solve Maze evolved on (`start_from`) where the main arbitrator hands it the robot.  The
# turns are evolved on the junctions their parents choose them at (`task_options`).  NOTES.md beside this file
# records the experiments behind each of these choices, with their numbers; docs/reproduction.md states each
# node's scale beside the paper's.  Delete `defaults` and the per-node runs/population/samples for the paper's
# scale everywhere.
#
# Regenerate the shipped results (trained/): hevo evolve examples/rescue/tree.yaml --from exit-room
#   (and --from follow-wall, turn-left, turn-right: or delete trained/ and run hevo evolve); the shipped
#   results took 444 min of evolution wall time on this repository's 2-core machine (docs/reproduction.md).
tree: rescue
root: rescue
results: trained
defaults:
  evolution: {runs: 4, population: 60, samples: 20}
  task_options: {rules: hevo-0.1}  # evolved under hevo 0.1's sensor model: a deviation (docs/simulator.md)
  posteval: {samples: 50}
nodes:
  rescue:
    kind: evolved-arbitrator
    reset_outputs: true  # evolved when a chosen child's outputs were zeroed: a deviation
    task: rescue
    task_options: {end_on_collision: false}  # evolved before collisions ended samples: a deviation
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right, near_robot]
    hidden: 10
    children: [exit-room, solve-maze-rescue, return-to-room]
    fitness: derived
    valid: {room: [exit-room], maze: [solve-maze-rescue], return: [return-to-room]}
    evolution: {runs: 10, population: 100, samples: 50, generations: 250}
    posteval: {samples: 100}
  exit-room:
    kind: evolved-primitive
    task: exit-room
    task_options: {end_on_collision: false}  # evolved before collisions ended samples: a deviation
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    evolution: {generations: 60}
  solve-maze:
    kind: evolved-arbitrator
    reset_outputs: true  # evolved when a chosen child's outputs were zeroed: a deviation
    task: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    children: [follow-wall, turn-left, turn-right]
    evolution: {runs: 10, population: 100, samples: 50, generations: 300}
    posteval: {samples: 100}
  solve-maze-rescue:
    kind: evolved-arbitrator
    reset_outputs: true  # evolved when a chosen child's outputs were zeroed: a deviation
    task: rescue-maze
    task_options: {end_on_collision: false}  # evolved before collisions ended samples: a deviation
    start_from: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    children: [follow-wall, turn-left, turn-right]
    evolution: {runs: 10, population: 100, samples: 50, generations: 100}
    posteval: {samples: 100}
  return-to-room:
    kind: evolved-arbitrator
    reset_outputs: true  # evolved when a chosen child's outputs were zeroed: a deviation
    task: return-to-room
    # evolved before collisions ended samples and with a uniform start heading (JBotEvolver's faces the dead end):
    # deviations
    task_options: {end_on_collision: false, start_heading: any}
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    children: [follow-wall, turn-left, turn-right]
    evolution: {runs: 10, population: 100, samples: 50, generations: 200}
    posteval: {samples: 100}
  follow-wall:
    kind: evolved-primitive
    task: follow-wall
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    evolution: {runs: 10, population: 100, samples: 50, generations: 100}
    posteval: {samples: 100}
  turn-left:
    kind: evolved-primitive
    task: turn-left
    task_options:
      mazes: &turn-mazes [leftturn0, leftturn1, "leftturn2:0", leftturn3, leftturn4, leftturn5, leftturn6,
                          "leftturn7:0", leftturn8, leftturn9, "inverse0:0", "inverse2:0"]
      turn_approach: [0.05, 0.25]
      side_turn_approach: [-0.05, 0.15]
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    evolution: {runs: 10, population: 100, samples: 50, generations: 100}
    posteval: {samples: 100}
  turn-right:
    kind: evolved-primitive
    task: turn-right
    task_options:
      mazes: *turn-mazes
      turn_approach: [0.05, 0.25]
      side_turn_approach: [-0.05, 0.15]
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    evolution: {runs: 10, population: 100, samples: 50, generations: 100}
    posteval: {samples: 100}
