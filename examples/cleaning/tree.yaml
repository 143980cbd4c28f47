# Fig. 8 of the paper: the dust-cleaning controller for two rooms joined by a corridor behind two doors.
# Three evolved behaviour arbitrators (main, change-room, open-door), two evolved primitives (clean,
# move-to-button), the preprogrammed *offline* push-button, and "Turn Right" reused from the rescue tree as
# enter-corridor (paper §7: the button is to the right of each door).
#
# Scale: the `defaults` are the same reduced scale as examples/rescue (docs/reproduction.md); delete them for the
# paper's 10 runs x 100 genomes x 50 samples.  enter-corridor needs examples/rescue evolved first.
# Regenerate the shipped results (trained/): hevo evolve examples/cleaning/tree.yaml --from clean
#   (and --from move-to-button: or delete trained/ and run hevo evolve)
tree: cleaning
root: main
results: trained
defaults:
  evolution: {runs: 4, population: 60, samples: 20}
  task_options: {rules: hevo-0.1}  # evolved under hevo 0.1's sensor model: a deviation (docs/simulator.md)
  posteval: {samples: 50}
nodes:
  main:
    kind: evolved-arbitrator
    reset_outputs: true  # evolved when a chosen child's outputs were zeroed: a deviation
    task: two-rooms
    task_options: {end_on_collision: false}  # evolved before collisions ended samples: a deviation
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, dust_0, dust_1, dust_2, dust_3, dust_4, dust_5,
             dust_6, dust_7, button_left, button_right]
    children: [clean, change-room]
    steps: 3000
    evolution: {generations: 30}
  clean:
    kind: evolved-primitive
    task: clean
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, dust_0, dust_1, dust_2, dust_3, dust_4, dust_5,
             dust_6, dust_7]
    outputs: [wheel_left, wheel_right, clean]
    steps: 1000
    evolution: {generations: 60}
  change-room:
    kind: evolved-arbitrator
    reset_outputs: true  # evolved when a chosen child's outputs were zeroed: a deviation
    task: change-room
    task_options: {end_on_collision: false}  # evolved before collisions ended samples: a deviation
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, button_left, button_right]
    children: [open-door, enter-corridor]
    steps: 1000
    evolution: {generations: 40}
  open-door:
    kind: evolved-arbitrator
    reset_outputs: true  # evolved when a chosen child's outputs were zeroed: a deviation
    task: open-door
    task_options: {end_on_collision: false}  # evolved before collisions ended samples: a deviation
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, button_left, button_right]
    children: [move-to-button, push-button]
    steps: 600
    evolution: {generations: 40}
  move-to-button:
    kind: evolved-primitive
    task: move-to-button
    task_options: {end_on_collision: false}  # evolved before collisions ended samples: a deviation
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, button_left, button_right]
    steps: 600
    evolution: {generations: 40}
  push-button:
    kind: preprogrammed
    behaviour: push-button
    options: {style: hevo-0.1, duration: 100, reach: 0.2}  # hevo 0.1's: every press 10 s, re-arming the doors
  enter-corridor:
    kind: reference
    tree: ../rescue/tree.yaml
    node: turn-right
