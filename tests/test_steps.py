"""The simulator's step functions one by one, against cases computed by hand (the kernel inlines them; the
episode-level tests are in test_sim.py, test_phases.py and test_rooms.py)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import arena

from hevo.sim.light import LATCH, READ, light_sensors, new_light_state
from hevo.sim.params import SimParams
from hevo.sim.physics import collide, move, wheel_speeds
from hevo.sim.rules import (
    RUNNING,
    clean_spot,
    drop_dust,
    press_button,
    region,
    room_of,
    sample_rules,
)
from hevo.sim.sensors import ir_at_pose, near_robot
from hevo.sim.tables import default_ir_table, default_light_table
from hevo.sim.world import (
    AXLE,
    COLLIDED,
    DT,
    IR_RANGE,
    REACHED_GOAL,
    REGION_ADVANCE,
    REGION_GOAL,
    REGION_NEUTRAL,
    REGION_WRONG,
    ROBOT_RADIUS,
    SENSORS,
    WRONG_WAY,
)


def rng(seed: int = 3) -> np.ndarray:
    return np.array([seed], dtype=np.uint64)


# ---- sensors


@pytest.mark.parametrize("gap", [0.05, IR_RANGE + 0.001])
def test_ir_draws_noise_for_hits_only_and_reads_0_with_nothing_in_reach(gap):
    """A wall `gap` m ahead of the body's edge: 5 cm off, the front sensors read it and draw their noise; beyond
    the rays' range (14 cm) nothing is in reach, every sensor reads 0 and the generator is untouched (the
    sensors return before casting a ray, hevo/sim/sensors.py)."""
    from hevo.sim.kernel import IR_ANGLES_DEG_ARR

    t = default_ir_table()
    p = SimParams(ir_noise=True).to_array()
    x_wall = ROBOT_RADIUS + gap
    wall = np.array([[x_wall, -0.5, x_wall + 0.1, 0.5]])
    n = len(IR_ANGLES_DEG_ARR)
    state = rng()
    got = ir_at_pose(0.0, 0.0, 0.0, wall, IR_ANGLES_DEG_ARR, np.zeros(n, np.int64), np.zeros(n), t.distances_cm,
                     t.row_coef, t.avg_coef, p, state)  # fmt: skip
    front = [SENSORS.index("ir_front_right"), SENSORS.index("ir_front_left")]
    if gap < IR_RANGE:
        assert (got[front] > 0).all() and state[0] != rng()[0]
    else:
        assert (got == 0).all() and state[0] == rng()[0]


# ---- physics
def test_move_goes_straight_and_turns_on_the_spot():
    assert move(0.0, 0.0, 0.0, 0.1, 0.1, 1.0, 0.0) == pytest.approx((DT * 0.1, 0.0, 0.0))
    x, y, th = move(1.0, 2.0, 0.3, -0.05, 0.05, np.cos(0.3), np.sin(0.3))
    assert (x, y) == (1.0, 2.0) and th == pytest.approx(0.3 + DT * 0.1 / AXLE)


def test_a_network_command_reaches_the_wheels_a_cycle_later_and_a_behaviour_now():
    # a network: the wheels move with the last command (clamped), the new one is kept for the next cycle
    vl, vr, nl, nr = wheel_speeds(1.0, 0.5, False, 0.3, -0.02, 0.0, 0.1, rng())
    assert (vl, vr) == (0.1, -0.02) and (nl, nr) == pytest.approx((0.1, 0.0))
    # a behaviour that sets the wheels itself: moves now; the actuator keeps the last network command
    vl, vr, nl, nr = wheel_speeds(0.0, 0.75, True, 0.04, 0.05, 0.0, 0.1, rng())
    assert (vl, vr) == pytest.approx((-0.1, 0.05)) and (nl, nr) == (0.04, 0.05)


def test_collide_pushes_the_body_out_to_touching_and_open_doors_let_it_through():
    b = arena([[0.05, -1.0, 0.15, 1.0]], (0.0, 0.0, 0.0))
    g = b.grid()
    args = (g.origin, g.shape, g.cell_base, g.cell_start, g.items, b.rects)
    x, y, touched = collide(0.03, 0.0, 0, *args, np.zeros(1, dtype=np.bool_), False)
    assert touched and x == pytest.approx(0.05 - ROBOT_RADIUS) and y == 0.0
    assert collide(0.0, 0.0, 0, *args, np.zeros(1, dtype=np.bool_), False) == (0.0, 0.0, False)  # 1.25 cm clear
    assert collide(0.03, 0.0, 0, *args, np.ones(1, dtype=np.bool_), True) == (0.03, 0.0, False)  # an open door


# ---- rules
def test_region_reads_the_label_under_the_robot_in_the_phase_layer():
    geom = np.array([[0.0, 0.0, 0.5, 0.5]])  # x0, y0, cell width, cell height
    shape = np.array([[2, 1]])
    labels = np.array([REGION_NEUTRAL, REGION_GOAL, REGION_WRONG, REGION_ADVANCE], dtype=np.int8)  # two layers
    args = (geom, shape, np.array([REGION_WRONG]), np.array([0]), labels, 0)
    assert region(*args, 0.2, 0.2, 0) == REGION_NEUTRAL
    assert region(*args, 0.7, 0.2, 0) == REGION_GOAL
    assert region(*args, 0.7, 0.2, 2) == REGION_ADVANCE
    assert region(*args, -0.1, 0.2, 0) == REGION_WRONG  # outside the grid


@pytest.mark.parametrize(
    ("touched", "end", "at_goal", "label", "near", "phase", "expected"),
    [
        (True, True, True, REGION_GOAL, False, 0, (COLLIDED, 0)),  # a collision ends it first
        (True, False, False, REGION_NEUTRAL, False, 0, (RUNNING, 0)),  # unless collisions do not end samples
        (False, True, True, REGION_WRONG, False, 0, (REACHED_GOAL, 0)),  # then the goal radius
        (False, True, False, REGION_ADVANCE, False, 0, (RUNNING, 1)),  # an ADVANCE region moves the task on
        (False, True, False, REGION_ADVANCE, False, 2, (RUNNING, 2)),  # ... not past its last phase
        (False, True, False, REGION_NEUTRAL, True, 1, (RUNNING, 2)),  # the teammate found, in its phase
        (False, True, False, REGION_NEUTRAL, True, 0, (RUNNING, 0)),  # ... only in its phase
        (False, True, False, REGION_GOAL, False, 2, (REACHED_GOAL, 2)),
        (False, True, False, REGION_WRONG, False, 0, (WRONG_WAY, 0)),
    ],
)
def test_sample_rules_in_their_order(touched, end, at_goal, label, near, phase, expected):
    assert sample_rules(touched, end, at_goal, label, near, phase, 3, 1) == expected


def test_dust_falls_every_period_up_to_the_most_on_the_floor():
    events = np.array([[[0.1, 0.1], [np.nan, np.nan], [0.2, 0.2], [0.3, 0.3]]])
    spots, alive = np.zeros((2, 2)), np.zeros(2, dtype=np.bool_)
    assert drop_dust(events, 0, 0, 10, 0, spots, alive, 2) == 1 and alive.tolist() == [True, False]
    assert drop_dust(events, 0, 1, 10, 15, spots, alive, 2) == 2 and alive.sum() == 1  # a NaN event drops none
    assert drop_dust(events, 0, 2, 10, 30, spots, alive, 2) == 4 and alive.all()  # the fourth finds no room
    assert spots.tolist() == [[0.1, 0.1], [0.2, 0.2]]


def test_clean_takes_the_nearest_spot_in_reach_and_nothing_beyond():
    spots = np.array([[0.06, 0.0], [0.045, 0.0], [0.5, 0.0]])
    alive = np.ones(3, dtype=np.bool_)
    assert clean_spot(0.0, 0.0, spots, alive, 0.03) and alive.tolist() == [True, False, True]
    assert clean_spot(0.0, 0.0, spots, alive, 0.03) and alive.tolist() == [False, False, True]
    assert not clean_spot(0.0, 0.0, spots, alive, 0.03)


def test_buttons_and_rooms():
    buttons = np.array([[[0.0, 0.1], [np.nan, np.nan]]])
    assert press_button(buttons, 0, 0.0, 0.05, 0.06, False) and not press_button(buttons, 0, 0.0, 0.0, 0.06, False)
    # JBotEvolver's: only from the button's room, farther from the corridor's middle (x = 0) than the button
    side = np.array([[[0.5, -0.12]]])
    assert press_button(side, 0, 0.6, 0.0, 0.2, True) and not press_button(side, 0, 0.4, 0.0, 0.2, True)
    areas = np.array([[[0.0, 0.0, 1.0, 1.0], [1.2, 0.0, 2.2, 1.0]]])
    assert [room_of(areas, 0, x, 0.5) for x in (0.5, 1.1, 1.5)] == [0, -1, 1]


# ---- sensors
def test_near_robot_sees_the_teammate_then_it_follows_the_trail_until_lost():
    lag, trail = 2, np.zeros((3, 2))
    near, tx, ty, seen, lost = near_robot(0, 0.0, 0.0, 0.1, 0.0, False, False, trail, lag, 0.15)
    assert near == 1.0 and seen and not lost and (trail == [0.1, 0.0]).all()  # the trail starts at the teammate
    for t, x in ((0, 0.01), (1, 0.02), (2, 0.03)):  # the kernel writes the robot's position after each move
        trail[t % 3] = (x, 0.0)
    near, tx, ty, seen, lost = near_robot(3, 0.04, 0.0, tx, ty, seen, lost, trail, lag, 0.15)
    assert (tx, ty) == (0.02, 0.0) and near == 1.0  # where the robot was lag cycles before
    near, tx, ty, seen, lost = near_robot(4, 1.0, 0.0, tx, ty, seen, lost, trail, lag, 0.15)
    assert near == 0.0 and lost
    near, *_ = near_robot(5, 0.02, 0.0, tx, ty, seen, lost, trail, lag, 0.15)
    assert near == 0.0  # once lost, off
    assert near_robot(0, 0.0, 0.0, np.nan, np.nan, False, False, trail, lag, 0.15)[0] == 0.0  # no teammate


def test_hevo01_light_latches_its_side_once_and_jbotevolver_reads_the_table():
    lt, lights = default_light_table(), np.array([[0.1, 0.3]])
    ir, sv = np.zeros(4), np.zeros(len(SENSORS))
    p = SimParams(ir_noise=False).to_array()
    lamps, eyes = new_light_state(1)
    light_sensors(lamps, eyes, 0, 0.0, 0.25, np.pi / 2, 0.0, 1.0, lights, 0, 1, ir, sv, rng(), p,
                  lt.distances_cm, lt.ref, lt.std, np.cos(np.radians(45.0)), False)  # fmt: skip
    assert sv[4:6].tolist() == [0.0, 1.0] and eyes[1, LATCH] == SimParams().light_latch - 1
    assert ir[2] > 0.0 and ir[1] == 0.0  # and the lateral IR across (light_ir_crossed, JBotEvolver's way)
    # JBotEvolver's sensor: the same light 1 cm beside the right sensor reads 1
    lamps, eyes = new_light_state(1)
    ir[:] = 0.0
    x = 0.1 - ROBOT_RADIUS - 0.01  # heading +y: the right sensor (-90 deg) looks along +x
    light_sensors(lamps, eyes, 0, x, 0.3, np.pi / 2, 0.0, 1.0, lights, 0, 1, ir, sv, rng(), p,
                  lt.distances_cm, lt.ref, lt.std, np.cos(np.radians(22.5)), True)  # fmt: skip
    assert sv[5] == 1.0 and eyes[1, READ] == 1.0 and sv[4] == 0.0
