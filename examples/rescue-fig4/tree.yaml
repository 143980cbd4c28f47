# Fig. 4 of the paper as published: the hierarchical rescue controller, under the paper's rules (collisions end
# samples; JBotEvolver's sensors: the defaults of every task, docs/simulator.md) and at the paper's scale
# (10 runs x 100 genomes x 50 samples, post-evaluation 100 samples per configuration, §4).
#
#   rescue (derived fitness)  ->  exit-room | solve-maze | return-to-room
#   solve-maze, return-to-room  ->  follow-wall | turn-left | turn-right   (the same three primitives)
#
# Network sizes, steps and generations where the paper's text is silent come from the authors' own configs and
# robot code (JBotEvolver conf_examples corridor_/left_/right_primitive at eb1d9fc: 3 hidden neurons, 300
# steps, 100 generations; StatsMain.java: Exit Room 4-10-2, Solve Maze 6-10-3, Return to Room 4-10-3, the
# main arbitrator 5-10-3).  The turns are evolved on the ten left-turn mazes, path 0 of each as the authors'
# left_primitive.conf has it (Turn Right on their mirror images), and Follow Wall on the four corridors, as the
# paper did.  Fig. 4's own generation counts are in the
# figure, not the text: the arbitrators' here (Solve Maze 300 as in solve_maze_preprogrammed.conf, Return to
# Room the same 300 as its sibling over the same primitives, the main arbitrator 200) and Exit Room's 300 are
# this project's choice (NOTES.md: at 100, Return to Room's fitness was still rising and capped the tree).
#
# Regenerate the results (trained/): hevo evolve examples/rescue-fig4/tree.yaml   (resumes where it stopped;
# run directories under runs/rescue-fig4/, checkpoints committed beside this file while it is in progress)
tree: rescue-fig4
root: rescue
results: trained
work: work          # run directories (checkpoints) beside this file, so an evolution in progress can be committed
defaults:
  evolution: {runs: 10, population: 100, samples: 50, generations: 100}
  posteval: {samples: 100}
nodes:
  rescue:
    kind: evolved-arbitrator
    task: rescue
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, near_robot]
    hidden: 10
    children: [exit-room, solve-maze, return-to-room]
    fitness: derived
    valid: {room: [exit-room], maze: [solve-maze], return: [return-to-room]}
    evolution: {generations: 200}
  exit-room:
    kind: evolved-primitive
    task: exit-room
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    hidden: 10
    # 300 as Solve Maze: at 100 (centre start) the best run solved 89 % and its failures were all collisions
    evolution: {generations: 300}
  solve-maze:
    kind: evolved-arbitrator
    task: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    hidden: 10
    children: [follow-wall, turn-left, turn-right]
    evolution: {generations: 300}
  return-to-room:
    kind: evolved-arbitrator
    task: return-to-room
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    hidden: 10
    children: [follow-wall, turn-left, turn-right]
    evolution: {generations: 300}
  follow-wall:
    kind: evolved-primitive
    task: follow-wall
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    hidden: 3
    steps: 300
  turn-left:
    kind: evolved-primitive
    task: turn-left
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    hidden: 3
    steps: 300
  turn-right:
    kind: evolved-primitive
    task: turn-right
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    hidden: 3
    steps: 300
