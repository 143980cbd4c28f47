"""The robot's body in the batched simulator: wheel actuators, differential-drive motion and push-out
collisions against the arena's rectangles (docs/simulator.md, "Step order" and "Collisions").

The kernel inlines these into its step; the virtual e-puck (hevo/robot/virtual.py) has pymunk's rigid-body
physics in their place.
"""

from __future__ import annotations

import numba as nb

from hevo.sim.geometry import GRID_CELL, grid_cell, push_out
from hevo.sim.jitopts import FASTMATH, fmax, fmin
from hevo.sim.rng import normal
from hevo.sim.world import AXLE, DT, ROBOT_RADIUS


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def wheel_speeds(left, right, direct, vl_prev, vr_prev, noise, max_speed, rng):
    """The wheel speeds (m/s) the robot moves with this cycle from the commands `left`, `right` in [0, 1], and the
    actuator's command for the next: `(vl, vr, vl_prev, vr_prev)`.

    A network's command reaches the wheels through the actuator, with its noise, a cycle later; a behaviour
    that sets the wheels itself (`direct`, JBotEvolver's) moves the robot now, and the actuator keeps the last
    network command (DifferentialDriveRobot.updateActuators: move, then apply the actuators)."""
    vl = vl_prev * (1.0 + noise * normal(rng))
    vr = vr_prev * (1.0 + noise * normal(rng))
    vl = fmin(fmax(vl, -max_speed), max_speed)
    vr = fmin(fmax(vr, -max_speed), max_speed)
    if direct:
        vl = (left - 0.5) * 2.0 * max_speed
        vr = (right - 0.5) * 2.0 * max_speed
    else:
        vl_prev = (left - 0.5) * 2.0 * max_speed
        vr_prev = (right - 0.5) * 2.0 * max_speed
    return vl, vr, vl_prev, vr_prev


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def move(x, y, th, vl, vr, cos_t, sin_t):
    """One Euler step of DT of a differential drive (cos_t, sin_t: of the heading th at the step's start)."""
    v = 0.5 * (vl + vr)
    return x + DT * v * cos_t, y + DT * v * sin_t, th + DT * (vr - vl) / AXLE


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def collide(x, y, s, grid_origin, grid_shape, grid_base, cell_start, items, rects, rect_door, doors_open):
    """The body pushed out of every rectangle of the grid cell under it (in the cell's order; open doors pass):
    `(x, y, touched)`, touched when it overlapped any."""
    touched = False
    c = grid_cell(grid_origin, grid_shape, grid_base, s, x, y, GRID_CELL)
    if c >= 0:
        for ci in range(cell_start[c], cell_start[c + 1]):
            q = items[ci]
            if doors_open and rect_door[q]:
                continue
            x, y, hit = push_out(x, y, ROBOT_RADIUS, rects[q, 0], rects[q, 1], rects[q, 2], rects[q, 3])
            touched = touched or hit
    return x, y, touched
