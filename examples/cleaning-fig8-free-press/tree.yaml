# Fig. 8 as examples/cleaning-fig8 has it, with one rule changed: the push button costs only the cycle it runs,
# as JBotEvolver's code charges it during evolution (OpenDoorBehavior's stoptime 0; TwoRoomsEnvironment charges
# the real robot's 28.4 s only for openings and only in post-evaluation).  The paper's text charges every press
# the real robot's time (§7), which examples/cleaning-fig8 follows; there Change Room crosses in 66 % of its
# samples in a median 705 of its 1000 cycles and the main arbitrator crosses under once a sample (paper: 2.86).
# This tree asks whether the paper's figures came from the code's rule: a deviation from the text, labelled.
#
#   main  ->  clean | change-room
#   change-room  ->  open-door | enter-corridor
#   open-door  ->  move-to-button | push-button (preprogrammed, offline, 1 cycle a press)
#
# Clean and Move to Button do not press the button: they are examples/cleaning-fig8's, and Enter Corridor is
# examples/rescue-fig4's Turn Right (run 5), as there.  Open Door, Change Room and the main arbitrator are evolved again,
# with examples/cleaning-fig8's inputs, sizes, steps and scale.
#
# Regenerate the results (trained/): hevo evolve examples/cleaning-fig8-free-press/tree.yaml   (resumes where
# it stopped; checkpoints committed in work/ beside this file while it is in progress)
tree: cleaning-fig8-free-press
root: main
results: trained
work: work
defaults:
  evolution: {runs: 10, population: 100, samples: 50, generations: 100}
  posteval: {samples: 100}
nodes:
  main:
    kind: evolved-arbitrator
    task: two-rooms
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, dust_0, dust_1, dust_2, dust_3, dust_4, dust_5,
             dust_6, dust_7, button_left, button_right]
    hidden: 10
    children: [clean, change-room]
    steps: 3000
  clean:
    kind: reference
    tree: ../cleaning-fig8/tree.yaml
    node: clean
  change-room:
    kind: evolved-arbitrator
    task: change-room
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, button_left, button_right]
    hidden: 10
    children: [open-door, enter-corridor]
    steps: 1000
  open-door:
    kind: evolved-arbitrator
    task: open-door
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, button_left, button_right]
    hidden: 10
    children: [move-to-button, push-button]
    steps: 600
  move-to-button:
    kind: reference
    tree: ../cleaning-fig8/tree.yaml
    node: move-to-button
  push-button:
    kind: preprogrammed
    behaviour: push-button
    # JBotEvolver's rules (closed doors only, from the room, within 20 cm), no time beyond the press's cycle
    options: {duration: 1, duration_near_wall: 1, reach: 0.2}
  enter-corridor:
    kind: reference
    tree: ../rescue-fig4/tree.yaml
    node: turn-right
    # a labelled deviation: the selected run (9) does not cross from beside the button; run 5 (98.2 % of the
    # turn mazes, 97.7 % fresh, against run 9's 98.9 / 97.5 %) crosses every time (cleaning-fig8/NOTES.md)
    run: 5
