"""The e-puck's constants, once: the simulator, the off-board runner, the virtual e-puck and the generated C
(codegen passes them into controller.h) all read them from here.  Sources: docs/firmware.md."""

from __future__ import annotations

import math

CONTROL_PERIOD_S = 0.1  # the paper's 10 Hz control cycle
WHEEL_RADIUS_M = 0.0205
STEPS_PER_REV = 1000  # motor steps per wheel revolution
STEP_M = 2 * math.pi * WHEEL_RADIUS_M / STEPS_PER_REV  # metres per motor step
TOP_SPEED_M_S = 0.1  # the paper's cap; a wheel command of 1 drives a wheel forward at it
MAX_STEPS_PER_S = 1000  # the e-puck1 motors' limit (e_set_speed_left/right)

IR_DEG = (-17.0, -50.0, -90.0, -150.0, 150.0, 90.0, 50.0, 17.0)  # IR0..IR7 from forward, left positive
# hevo's four IR inputs (front right, right, left, front left) among the robot's IR0..IR7
IR_INDEX = (0, 2, 5, 7)
# the inputs the robot can feed a controller (hevo.sim.world.SENSORS): four IR, the two flash detectors, and the
# near-robot input (a range-and-bearing board, or the operator's key off board); not the simulated dust spots
# and buttons of the two-rooms task
ROBOT_INPUTS = ("ir_front_right", "ir_right", "ir_left", "ir_front_left", "light_left", "light_right", "near_robot")
# the flash detectors read the ambient light of the lateral sensors: light_left <- IR5, light_right <- IR2
AMBIENT_INDEX = (5, 2)
