# Fig. 4 of the paper: the hierarchical rescue controller — three evolved behaviour arbitrators over four
# evolved behaviour primitives. Children are evolved before parents; the main arbitrator uses the derived
# fitness (paper §5.2.3): in the room "Exit Room" is the valid choice, in the maze "Solve Maze", once the
# teammate is found "Return to Room".
#
# Scale: the three maze primitives (Follow Wall, Turn Left, Turn Right), Solve Maze and Return to Room at the
# paper's scale (10 runs x 100 genomes x 50 samples, 100 generations, 100 post-evaluation samples per
# configuration), but Solve Maze runs 300 generations and Return to Room 200 (best / mean run solved at 100, 200,
# 300 generations: Solve Maze 88.3 / 75.9 %, 94.5 / 83.1 %, 95.8 / 84.7 %; Return to Room 91.5 / 80.3 %, 94.5 /
# 82.3 %); Solve Maze (rescue), which the main arbitrator chooses, is Solve Maze evolved 100 generations further
# where it is handed the robot (below); the main arbitrator (10 runs x 100 genomes, 250 generations, 20 samples; the
# paper's post-evaluation) and Exit Room at the reduced `defaults` below.  docs/reproduction.md states each node's
# scale beside the paper's.  Delete `defaults` and the per-node runs/population/samples for the paper's scale
# everywhere.
#
# The turns: Return to Room's arbitrator can choose a turn only once it senses the junction's opening, so the
# turn it chooses starts (is reset) at the junction itself, and every junction on the way back has a side
# opening beside a straight way on.  Turns evolved in the paper's ten mazes as they are failed there (Return to
# Room 26.8 % over them, 81.5 % over the preprogrammed turns): two of those mazes' paths go straight past the
# opening or turn the other way, so "turn left" was ambiguous at exactly such junctions, and the robot always
# started a cell or two before the turn.  So the turns are evolved on the paths that turn (or start in the
# junction), plus the two `inverse` mazes' turns into a side opening.  Solve Maze chooses its turns early, a
# corridor before a junction with a wall ahead, so those paths start 5-25 cm before the turn's cell centre
# (`turn_approach`); the side openings start from 5 cm past the centre to 15 cm before it
# (`side_turn_approach`), where Return to Room chooses them.  Side openings started 0-5 cm before the centre /
# up to 5 cm past it (python tools/turn_window.py), and Return to Room's best run over the turns:
#
#   side openings started       Turn Left        Turn Right       Return to Room
#   5-25 cm before, as the rest  20 % / -         31 % / -         69.5 %
#   0-15 cm before               58 % / 15 %      83 % / 57 %      88.0 %
#   5 cm past to 15 cm before    91 % / 53 %      88 % / 51 %      91.5 %  (shipped; 94.5 % at 200 generations)
#
# Started 0-15 cm before every turn, Solve Maze fell to 56-71 % in six runs.  Over the 0-15 cm turns, most of
# Return to Room's failures were at the central junction, reached along the cross corridor: it steers by
# switching between the turns and last chose the turn towards the room a median 3 cm past the junction's
# centre.  Over the shipped turns it chooses it a median 2 cm before the centre in solved samples, and 6 of the
# 192 samples (50 per arm) that reach that junction fail there.
#
# Follow Wall is evolved with side alcoves as neutral ground, so it hugs one wall.  Evolved with
# `task_options: {side_openings: wrong}` instead (it must pass openings on both sides; 93.5 % best), it did not
# change Return to Room (over the turns then shipped, 10 runs at the paper's scale reached 71.8 % best and
# 55.4 % mean), and the arbitrator still gives Follow Wall 0.3 % of its cycles, steering by switching between
# the two turns.
#
# The main arbitrator over Solve Maze itself, 10 runs x 100 genomes x 100 generations: 91.0 % best on its 200
# post-evaluation samples, runs at 87.5, 86.0, 78.5, 21.0, 84.5, 84.5, 89.0, 91.0, 90.0 and 0 % (71.2 % mean).  With
# 60 genomes over Return to Room at 100 generations (91.5 %) and Solve Maze at 200 (94.5 %) it reached 86.5 % best,
# 33.7 % mean, six runs near 0 % in local optima of the derived fitness.  Return to Room (94.5 %) x Solve Maze
# (95.8 %) is 90.5 %: for the paper's 94 % both children must solve more.  Solve Maze at 450 generations (97.5 %
# best) and Return to Room at 250 (94.5 %) did not get there: the main arbitrator over them, evolved the same way,
# reached 85.5 % best and 26.9 % mean, seven runs under 10 % in local optima of the derived fitness, so they are not
# shipped.
#
# Where that 91.0 % tree failed (python tools/failures.py): 15 of its 18 failed post-evaluation samples fail in the
# maze, 4 of them after the main arbitrator chose another child in the maze (which resets Solve Maze).  It hands
# the robot to Solve Maze 3-7 cm past the door line; Solve Maze's own task starts it 10-20 cm past.  There Solve
# Maze solves 93.4 % against 96.2 % on its own task, 94.9 % when started 10-15 cm past it (python
# tools/handed.py --samples 250, 1000 samples each).  Evolved on `rescue-maze` itself (the maze phase from where
# it is handed over; end_on_collision, 10 runs x 250 generations, 63 min), Solve Maze reached 92.8 % best on its
# post-evaluation but 91.6 % on rescue-maze as the whole task runs it (no end on collision), so it is not
# shipped.  The main arbitrator over the shipped children with the paper's 50 samples (5 runs x 100 genomes x 80
# generations, 63.9 min) solved 87.5, 0, 65.5, 0.5 and 85.0 %: two of five runs still in local optima of the
# derived fitness, and none better than the 20-sample runs, so it is not shipped either.
#
# Solve Maze (rescue), `start_from: solve-maze` (incremental evolution, docs/tree.md): every run starts from
# Solve Maze's selected genome and mutants of it, evolved on `rescue-maze`, the maze phase from where the main
# arbitrator hands it over, as the whole task runs it (no end on collision).  10 runs x 100 x 50 x 100
# generations, 27 min: its runs solved 93.0-96.8 % of their 400 post-evaluation samples (95.5 % mean), the
# selected one 95.9 % of 1000 rescue-maze samples (python tools/handed.py --node solve-maze-rescue --samples
# 250), against Solve Maze's 93.4 %.  The main arbitrator over it (10 runs x 100 genomes x 20 samples):
#
#   generations   post-evaluation     best     mean     runs > 89 %   runs >= 80 %   runs (solved)
#   100           50 per config.      94.0 %   78.0 %   2             8              87, 0, 94, 87, 82, 93.5, 78, 88,
#                                                                                    87.5, 83.5
#   150           50 per config.      96.0 %   78.0 %   3             8              88.5, 0, 89, 96, 90, 89.5, 72,
#                                                                                    88.5, 80, 87
#   150           100, the paper's    94.2 %   77.4 %   2             8              88.5, 0, 89, 94.2, 87.2, 89.5,
#                                                                                    71.8, 88.2, 80.2, 85
#   200           100, the paper's    92.5 %   78.6 %   5             7              92, 7.8, 92.5, 91.5, 77.2, 87.8,
#                                                                                    71, 89.2, 88, 89.2
#   250 (shipped) 100, the paper's    93.0 %   89.5 %   6             10             93, 90.2, 88.8, 92, 86.5, 89.5,
#                                                                                    84, 90.5, 87.5, 92.8
#
# The rows are the same ten runs carried on (the same seeds), post-evaluated on the paper's 100 samples per light
# configuration (400); on 50 (the reduced default) the 150-generation run read 96.0 %.  On 250 samples per
# configuration (1000) the best runs at 150 generations solved 92.8, 89.7, 89.5 and 89.1 %, at 200 generations
# 91.9, 91.8, 91.4 and 89.3 %; at 250 (shipped, 125.4 min) the runs solved 92.8, 91.2, 89.6, 91.1, 86.0, 90.4, 82.9,
# 89.7, 88.8 and 91.3 % (92.8 % best, 89.4 % mean, 7 runs > 89 %, 10 >= 80 %).  The 150 generations' 94.2 % was its
# best run's reading on 400 samples: on 1000 that run solves 92.8 %, as the 250 generations' best does.
#
# Where runs stall (python tools/failures.py TREE --run N, on a run's checkpoint): the derived fitness has two
# plateaus near 1.4, and leaving either takes two changes at once, each worth less alone.  On one, the arbitrator
# gives the room to Exit Room (98 % of its cycles) and then switches between Exit Room (30 %) and Solve Maze (70 %)
# in the start corridor, so every sample runs out of time in its first three cells (run 1 at generation 142: 0 %
# solved, fitness 1.39): it must hold Solve Maze through the maze and choose Return to Room at the teammate.  On
# the other, it gives the room to Solve Maze (99 %), which finds the exit too, and the maze and the way back to
# their valid children: -1 + 1 + 1 and the time bonus (run 4 at generation 23: 75.2 % solved, fitness 1.18; at 250:
# 86.5 %, fitness 1.37): it must choose Exit Room in the room and Solve Maze at the door.  Best fitness first passed
# 2.5 at generations 55, 205, 27, 42, never, 7, 134, 25, 120 and 124; the runs that left by generation 55 solved
# 88.8-93.0 % at 250, the later ones 84.0-92.8 %.  So some runs are still leaving a plateau late, and the rest sit
# at 88-93 %, about the 89 % line, under the ceiling of about 93-95 % their children set.
#
# Return to Room carried on the same way (not shipped): `start_from: return-to-room`, task return-to-room with
# `task_options: {start_heading: in}` (facing the arm's dead end, as the robot meets its teammate), 10 runs x 100
# x 50 x 100 generations, 37.8 min.  Its runs solved 91.5-97.8 % of their 400 post-evaluation samples (94.6 %
# mean), the selected one 97.3 % of 1000 such samples against Return to Room's 93.2 % (python tools/handed.py
# --node return-to-room --task return-to-room --options '{"start_heading": "in"}' --samples 250).  The main
# arbitrator over it, evolved as the one then shipped (150 generations, 78.0 min), solved 91.8, 89, 87, 0.2, 89.2, 91.2,
# 80.8, 88.5, 89 and 81.2 % (91.8 % best, 78.8 % mean, 3 runs > 89 %, 9 >= 80 %); runs 3, 6, 7 and 9 ended at a
# best fitness of 1.5-2.3, in local optima of the derived fitness.  On 1000 samples its runs solved 91.3 % best
# and 4 runs > 89 %, as the tree's at 150 generations (92.8 %, 4).  Its best run failed 33 of the 400 samples
# (python tools/failures.py): 23 in the maze, all wrong way, and 10 on the way back (8 wrong way, 2 out of time),
# against 11 over Return to Room: its start in the arm is not where the whole task loses the way back.
#
# Regenerate the shipped results (trained/): hevo evolve examples/rescue/tree.yaml --from exit-room
#   (and --from follow-wall, turn-left, turn-right: or delete trained/ and run hevo evolve); the shipped
#   results took 315 min of evolution wall time on this repository's 2-core machine (docs/reproduction.md).
tree: rescue
root: rescue
results: trained
defaults:
  evolution: {runs: 4, population: 60, samples: 20}
  posteval: {samples: 50}
nodes:
  rescue:
    kind: evolved-arbitrator
    task: rescue
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right, near_robot]
    hidden: 10
    children: [exit-room, solve-maze-rescue, return-to-room]
    fitness: derived
    valid: {room: [exit-room], maze: [solve-maze-rescue], return: [return-to-room]}
    evolution: {runs: 10, population: 100, generations: 250}
    posteval: {samples: 100}
  exit-room:
    kind: evolved-primitive
    task: exit-room
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
    evolution: {generations: 60}
  solve-maze:
    kind: evolved-arbitrator
    task: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    children: [follow-wall, turn-left, turn-right]
    evolution: {runs: 10, population: 100, samples: 50, generations: 300}
    posteval: {samples: 100}
  solve-maze-rescue:
    kind: evolved-arbitrator
    task: rescue-maze
    start_from: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    children: [follow-wall, turn-left, turn-right]
    evolution: {runs: 10, population: 100, samples: 50, generations: 100}
    posteval: {samples: 100}
  return-to-room:
    kind: evolved-arbitrator
    task: return-to-room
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
