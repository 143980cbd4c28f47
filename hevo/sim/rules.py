"""The task rules a sample runs under (docs/simulator.md, "Rules"): the region under the robot, the phases of a
task in phases, the end of a sample (collision, goal, wrong way), and the two rooms' dust, buttons and doors.

The kernel inlines these into its step; the virtual e-puck (hevo/robot/virtual.py) ends its episodes with
`region` and `sample_rules` too, so both judge a pose alike.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hevo.sim.jitopts import FASTMATH
from hevo.sim.world import COLLIDED, REACHED_GOAL, REGION_ADVANCE, REGION_GOAL, REGION_WRONG, ROBOT_RADIUS, WRONG_WAY

RUNNING = -1  # what `sample_rules` returns while the sample goes on


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def region(geom, shape, outside, start, labels, s, x, y, layer_off):
    """The region label under (x, y) in sample s (its `outside` label beyond the grid), from the label layer
    at `layer_off` (a task in phases has one layer per phase)."""
    i = int(np.floor((x - geom[s, 0]) / geom[s, 2]))
    j = int(np.floor((y - geom[s, 1]) / geom[s, 3]))
    if i < 0 or j < 0 or i >= shape[s, 0] or j >= shape[s, 1]:
        return outside[s]
    return labels[start[s] + layer_off + j * shape[s, 0] + i]


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def sample_rules(touched, end_on_collision, at_goal, label, near, phase, n_phases, phase_on_near):
    """What this cycle's end means for the sample: `(status, phase)`, status RUNNING or the one it ends with.

    In order: a collision ends it (when collisions end samples); the goal reached (`at_goal`: within the goal
    radius, or a door opened where that is the goal); entering an ADVANCE region — or sensing the teammate in
    the phase that waits for it — moves a task in phases on; a GOAL region ends it solved, a WRONG one wrong
    way."""
    if touched and end_on_collision:
        return COLLIDED, phase
    if at_goal:
        return REACHED_GOAL, phase
    advance = (label == REGION_ADVANCE) or (near and phase == phase_on_near)
    if advance and phase + 1 < n_phases:
        return RUNNING, phase + 1
    if label == REGION_GOAL:
        return REACHED_GOAL, phase
    if label == REGION_WRONG:
        return WRONG_WAY, phase
    return RUNNING, phase


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def drop_dust(events, s, next_event, period, t, spots, alive, most):
    """Two rooms: every `period` cycles the next scheduled spot appears (a NaN event drops none), while fewer
    than `most` are on the floor.  Returns the next event's index."""
    while next_event < events.shape[1] and next_event * period <= t:
        if not np.isnan(events[s, next_event, 0]) and alive.sum() < most:
            for q in range(most):
                if not alive[q]:
                    alive[q] = True
                    spots[q, 0] = events[s, next_event, 0]
                    spots[q, 1] = events[s, next_event, 1]
                    break
        next_event += 1
    return next_event


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def clean_spot(x, y, spots, alive, reach):
    """The clean actuator: the nearest spot within `reach` of the body edge goes.  False when none is in reach
    (the robot then stops: the actuator holds it while it cleans)."""
    best = -1
    bd = reach + ROBOT_RADIUS
    for q in range(alive.shape[0]):
        if alive[q]:
            dq = np.sqrt((spots[q, 0] - x) ** 2 + (spots[q, 1] - y) ** 2)
            if dq <= bd:
                bd = dq
                best = q
    if best < 0:
        return False
    alive[best] = False
    return True


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def press_button(buttons, s, x, y, reach, from_room):
    """The push-button behaviour's end result: whether a button of sample s is within `reach` of the centre
    and, `from_room`, the robot on its room's side of it (farther from the corridor's middle, x = 0: JBotEvolver's
    OpenDoorBehavior, so a robot shut in the corridor cannot open the doors)."""
    opened = False
    for q in range(buttons.shape[1]):
        bx = buttons[s, q, 0]
        if (bx - x) ** 2 + (buttons[s, q, 1] - y) ** 2 <= reach**2 and (not from_room or abs(x) > abs(bx)):
            opened = True
    return opened


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def room_of(areas, s, x, y):
    """Two rooms: the room (0, 1) whose area holds (x, y), or -1 in neither (the doorway)."""
    room = -1
    for q in range(2):
        if areas[s, q, 0] <= x <= areas[s, q, 2] and areas[s, q, 1] <= y <= areas[s, q, 3]:
            room = q
    return room
