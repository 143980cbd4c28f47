# Fig. 8 of the paper as published: the dust-cleaning controller for two rooms joined by a corridor behind two
# doors, under the paper's rules (collisions end samples; JBotEvolver's sensors: the defaults of every task,
# docs/simulator.md) and at the paper's scale (10 runs x 100 genomes x 50 samples, post-evaluation 100 samples
# per configuration, §4).
#
#   main  ->  clean | change-room
#   change-room  ->  open-door | enter-corridor
#   open-door  ->  move-to-button | push-button (preprogrammed, offline)
#
# Network sizes and steps where the paper's text is silent come from the authors' own configs (JBotEvolver
# conf_examples at eb1d9fc: go_to_button_primitive 4 IR + 2 button, 5 hidden, 300 steps; forage_primitive 4 IR +
# 8 dust, 5 hidden, 3000 steps); no config exists for Open Door, Change Room or the main arbitrator (10 hidden,
# this project's steps).  Enter Corridor is the paper's reuse of Section 5's Turn Right: here the one of the
# faithful rescue tree (examples/rescue-fig4), which must be evolved first; its run 5, not the selected run 9,
# which does not cross from beside the button (a labelled deviation, NOTES.md).  Generations (100 everywhere) are
# JBotEvolver's template default, the paper's text gives none.  examples/cleaning is the earlier tree at a
# reduced scale and under hevo 0.1's rules.
#
# Regenerate the results (trained/): hevo evolve examples/cleaning-fig8/tree.yaml   (resumes where it stopped;
# checkpoints committed in work/ beside this file while it is in progress)
tree: cleaning-fig8
root: main
results: trained
work: work          # run directories (checkpoints) beside this file, so an evolution in progress can be committed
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
    kind: evolved-primitive
    task: clean
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, dust_0, dust_1, dust_2, dust_3, dust_4, dust_5,
             dust_6, dust_7]
    outputs: [wheel_left, wheel_right, clean]
    hidden: 5
    steps: 3000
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
    kind: evolved-primitive
    task: move-to-button
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, button_left, button_right]
    hidden: 5
    steps: 300
  push-button:
    kind: preprogrammed
    behaviour: push-button
    # JBotEvolver's: opens closed doors from the room within 20 cm; a press costs the real robot's 28.4 s
    # (32.5 s beside a wall)
    options: {duration: 284, duration_near_wall: 325, reach: 0.2}
  enter-corridor:
    kind: reference
    tree: ../rescue-fig4/tree.yaml
    node: turn-right
    # a labelled deviation: the selected run (9) does not cross from beside the button; run 5 (98.2 % of the
    # turn mazes, 97.7 % fresh, against run 9's 98.9 / 97.5 %) crosses every time (cleaning-fig8/NOTES.md)
    run: 5
