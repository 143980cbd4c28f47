"""Kinematics, collisions and sensors of the batched simulator against hand-computed cases."""

import numpy as np
import pytest
from conftest import QUIET, arena, constant_genome, run_one

from hevo.sim.kernel import SimParams, ctrnn_program, simulate
from hevo.sim.tables import default_ir_table
from hevo.sim.world import AXLE, COLLIDED, DT, ROBOT_RADIUS, SENSORS

STILL = constant_genome(0.5, 0.5)


def test_straight_line_with_one_step_of_latency():
    out, rec = run_one(constant_genome(0.75, 0.75), arena([], (0.0, 0.0, 0.0)), steps=11)
    x = rec.poses[0, :, 0]
    assert x[0] == 0.0  # step 0 moves with the initial (zero) speeds
    v = (0.75 - 0.5) * 2 * 0.1
    assert x[10] == pytest.approx(10 * DT * v)
    assert out.status[0] == 0 and out.steps[0] == 11


def test_differential_drive_arc_by_hand():
    ol, orr = 0.6, 0.9
    out, rec = run_one(constant_genome(ol, orr), arena([], (0.1, -0.2, 0.3)), steps=30)
    vl, vr = (ol - 0.5) * 0.2, (orr - 0.5) * 0.2
    x, y, th = 0.1, -0.2, 0.3
    want = []
    for t in range(30):
        if t > 0:
            v = (vl + vr) / 2
            x, y, th = x + DT * v * np.cos(th), y + DT * v * np.sin(th), th + DT * (vr - vl) / AXLE
        want.append((x, y, th))
    assert rec.poses[0] == pytest.approx(np.array(want), abs=1e-12)


def test_speed_is_capped():
    # o = 1 gives 0.1 m/s; noise cannot push a wheel beyond the cap
    p = SimParams(wheel_noise=0.5, ir_noise=False, end_on_collision=False, jbot_compat=False)
    _, rec = run_one(constant_genome(0.9999, 0.9999), arena([], (0.0, 0.0, 0.0)), steps=200, params=p)
    step = np.diff(rec.poses[0, :, 0])
    assert step.max() <= 0.1 * DT + 1e-12


def test_collision_pushes_out_and_flags():
    wall = [0.2, -1.0, 0.3, 1.0]
    out, rec = run_one(constant_genome(0.99, 0.99), arena([wall], (0.0, 0.0, 0.0)), steps=100)
    assert rec.poses[0, -1, 0] == pytest.approx(0.2 - ROBOT_RADIUS)
    assert out.collisions[0] > 0
    ended = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=True, jbot_compat=False)
    out, rec = run_one(constant_genome(0.99, 0.99), arena([wall], (0.0, 0.0, 0.0)), steps=100, params=ended)
    assert out.status[0] == COLLIDED
    # first contact: the centre would pass 0.2 - r on that step
    v = 0.98 * 0.1
    first = int(np.ceil((0.2 - ROBOT_RADIUS) / (DT * v)))
    assert out.steps[0] == first + 1


def _ir_expected(d_cm_rays, row):
    """Independent implementation of docs/simulator.md (noise off, no offset)."""
    tab = default_ir_table()
    vals = []
    for d in d_cm_rays:
        raw = np.interp(d, tab.distances_cm, tab.ref[row])
        if raw <= 9.405:
            vals.append(0.0)
            continue
        if raw >= tab.avg[0]:
            vals.append(1.0)
            continue
        for i in range(1, len(tab.avg)):
            hi, lo = tab.avg[i - 1], tab.avg[i]
            if lo <= raw <= hi:
                dd = tab.distances_cm[i - 1] + (hi - raw) / (hi - lo) * (tab.distances_cm[i] - tab.distances_cm[i - 1])
                vals.append(max(0.0, 1 - dd / 12))
                break
    return np.mean(sorted(vals, reverse=True)[:4])


@pytest.mark.parametrize("d", [0.005, 0.01, 0.02, 0.035, 0.05, 0.08, 0.11])
@pytest.mark.parametrize("row", [0, 5])
def test_lateral_ir_matches_the_table(d, row):
    # robot facing +x; its right sensor (-90 deg) looks at -y; a wall below at distance d from the sensor
    y_face = -(ROBOT_RADIUS + d)
    wall = [-1.0, y_face - 0.1, 1.0, y_face]
    _, rec = run_one(STILL, arena([wall], (0.0, 0.0, 0.0), ir_row=row), steps=1)
    angles = np.radians(np.linspace(-35, 35, 7))
    want = _ir_expected(100 * d / np.cos(angles), row)
    got = rec.sensors[0, 0, SENSORS.index("ir_right")]
    assert got == pytest.approx(want, abs=1e-9)
    assert rec.sensors[0, 0, SENSORS.index("ir_left")] == 0.0


def test_front_sensor_at_its_own_angle():
    # rotate the robot so that the -17 deg sensor faces the wall squarely
    d = 0.03
    th = np.radians(17.0)
    x_face = ROBOT_RADIUS + d
    wall = [x_face, -1.0, x_face + 0.1, 1.0]
    _, rec = run_one(STILL, arena([wall], (0.0, 0.0, th), ir_row=2), steps=1)
    angles = np.radians(np.linspace(-35, 35, 7))
    assert rec.sensors[0, 0, 0] == pytest.approx(_ir_expected(100 * d / np.cos(angles), 2), abs=1e-9)


def test_grazing_rays_are_ignored():
    # turn the robot so its +17 deg sensor looks along +x, with a wall just beside that direction: every ray
    # that reaches the wall meets it at >= 55 deg incidence
    wall = [0.04, 0.02, 0.3, 0.03]
    batch = arena([wall], (0.0, 0.0, np.radians(-17.0)))
    _, rec = run_one(STILL, batch, steps=1)
    front_left = SENSORS.index("ir_front_left")
    assert rec.sensors[0, 0, front_left] == 0.0
    no_cutoff = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False, jbot_compat=False, ir_min_cos=0.0)
    _, rec = run_one(STILL, batch, steps=1, params=no_cutoff)
    assert rec.sensors[0, 0, front_left] > 0.1


def test_ir_noise_and_offset_change_readings_but_stay_in_range():
    wall = [-1.0, -(ROBOT_RADIUS + 0.03) - 0.1, 1.0, -(ROBOT_RADIUS + 0.03)]
    batch = arena([wall], (0.0, 0.0, 0.0))
    noisy = SimParams(wheel_noise=0.0, ir_noise=True, end_on_collision=False, jbot_compat=False)
    _, a = run_one(STILL, batch, steps=50, params=noisy)
    r = a.sensors[0, :, SENSORS.index("ir_right")]
    assert r.std() > 0 and r.min() >= 0 and r.max() <= 1


def test_light_flash_latches_15_steps_on_its_side_once():
    # robot drives +y past a light on its right (x = +0.1); the light flashes within 0.1 m in y
    light = [(0.1, 0.3)]
    out, rec = run_one(constant_genome(0.75, 0.75), arena([], (0.0, 0.0, np.pi / 2), lights=light), steps=200)
    right = rec.sensors[0, :, SENSORS.index("light_right")]
    left = rec.sensors[0, :, SENSORS.index("light_left")]
    assert left.sum() == 0
    assert right.sum() == 15
    on = np.flatnonzero(right)
    assert np.all(np.diff(on) == 1)


def test_sensed_light_raises_the_opposite_lateral_ir_in_jbot_mode():
    light = [(0.1, 0.0)]
    batch = arena([], (0.0, 0.0, np.pi / 2), lights=light)
    _, crossed = run_one(STILL, batch, steps=1)
    p = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False, jbot_compat=False, light_ir_crossed=False)
    _, same = run_one(STILL, batch, steps=1, params=p)
    i_left, i_right = SENSORS.index("ir_left"), SENSORS.index("ir_right")
    assert crossed.sensors[0, 0, i_left] > 0.3 and crossed.sensors[0, 0, i_right] == 0
    assert same.sensors[0, 0, i_right] > 0.3 and same.sensors[0, 0, i_left] == 0


def test_near_robot_sensor_stays_off_once_lost():
    batch = arena([], (0.0, 0.0, 0.0), teammate=(0.1, 0.0))
    _, rec = run_one(constant_genome(0.9, 0.9), batch, steps=40)
    near = rec.sensors[0, :, SENSORS.index("near_robot")]
    first_off = np.flatnonzero(near == 0)[0]
    assert near[:first_off].all() and first_off > 3
    assert not near[first_off:].any()


def test_same_sample_same_noise_for_every_genome():
    wall = [-1.0, -0.2, 1.0, -0.1]
    batch = arena([wall], (0.0, 0.0, 0.0))
    p = SimParams(end_on_collision=False)
    g = np.stack([constant_genome(0.7, 0.8)] * 3)
    out, _ = simulate(g, batch, program=ctrnn_program([0, 1, 2, 3], 2), steps=100, params=p)
    assert len(set(out.final_dist)) == 1


# ---- JBotEvolver's e-puck sensors (rules: jbotevolver; docs/simulator.md)
JBOT = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False, jbot_compat=False, jbot_sensors=True,
                 light_cone_deg=45.0)  # fmt: skip


@pytest.mark.parametrize("gap_cm", [12.0, 12.5, 13.5])
def test_ir_reads_zero_from_12_cm_on_as_jbotevolver_did(gap_cm):
    """A wall 12 cm or more ahead of the right sensor: JBotEvolver's table stops at 12 cm and reads 0 beyond;
    hevo 0.1 kept the last row's value (3 of 8 rows read above 0 there)."""
    g = gap_cm / 100
    wall = [-1.0, -(ROBOT_RADIUS + g) - 0.1, 1.0, -(ROBOT_RADIUS + g)]
    batch = arena([wall], (0.0, 0.0, 0.0), ir_row=6)  # a row that reads 0.368 at 12 cm in hevo 0.1's model
    i_right = SENSORS.index("ir_right")
    _, rec = run_one(STILL, batch, steps=1, params=JBOT)
    assert rec.sensors[0, 0, i_right] == 0.0
    _, old = run_one(STILL, batch, steps=1)
    assert old.sensors[0, 0, i_right] > 0.1


def test_ir_noise_comes_from_the_upper_brackets_integer_std():
    from hevo.sim.tables import default_ir_table, ir_raw_jbot

    t = default_ir_table()
    coef, ref, std = t.row_coef, t.ref[0], t.std[0]
    d = 2.5  # between 2 and 3 cm: the 3 cm point's std, truncated
    base = ir_raw_jbot(t.distances_cm, coef, 0, d, 0.0)
    assert ir_raw_jbot(t.distances_cm, coef, 0, d, 1.0) - base == pytest.approx(np.floor(std[5]))
    assert ir_raw_jbot(t.distances_cm, coef, 0, 0.0, 1.0) == ref[0]  # at 0 cm: no noise
    assert ir_raw_jbot(t.distances_cm, coef, 0, 12.0, 1.0) == 0.0


@pytest.mark.parametrize(("d_cm", "expected"), [(0.0, 1.0), (5.0, 1.0), (11.0, 1.0), (12.0, 1 - 12 / 13),
                                                (12.6, 1 - 12.6 / 13), (13.0, 1.0), (13.9, 1.0)])  # fmt: skip
def test_light_table_readings_at_known_distances(d_cm, expected):
    """EpuckLightSensor, noise off: 1 - d'/13 through the sensor's own row, above 0.1 read as 1; from 13 cm
    (the table's end) the reading 0 falls below the row's first value and reads 1, as it did in JBotEvolver."""
    from hevo.sim.tables import default_light_table, light_input

    t = default_light_table()
    for row in range(t.ref.shape[0]):
        assert light_input(t.distances_cm, t.ref[row], t.std[row], d_cm, 0.0) == pytest.approx(expected, abs=1e-9)


def test_a_light_is_sensed_once_latched_15_steps_and_boosts_the_crossed_ir_a_step_later():
    # the robot drives +y past a light 8 cm to the right of its right edge: JBotEvolver's sensors
    light = [(ROBOT_RADIUS + 0.08, 0.3)]
    batch = arena([], (0.0, 0.0, np.pi / 2), lights=light)
    _, rec = run_one(constant_genome(0.75, 0.75), batch, steps=200, params=JBOT)
    right = rec.sensors[0, :, SENSORS.index("light_right")]
    left = rec.sensors[0, :, SENSORS.index("light_left")]
    ir_left = rec.sensors[0, :, SENSORS.index("ir_left")]
    assert left.sum() == 0
    on = np.flatnonzero(right == 1.0)
    assert len(on) == 15 and np.all(np.diff(on) == 1), "one sensing, held 15 steps"
    assert np.all(right[on[-1] + 1 :] == 0), "the light is ignored once sensed"
    boosted = np.flatnonzero(ir_left > 0)
    assert list(boosted) == [on[0] + 1], "the opposite lateral IR rises once, the step after"
    assert ir_left[on[0] + 1] == pytest.approx(0.35, abs=0.2)


def test_recorded_trajectories_of_fixed_genomes_are_unchanged():
    """tests/golden.py: poses of every step, noise off, as the simulator before its restructuring wrote them."""
    import golden

    want = np.load(golden.FILE)
    got = golden.trajectories()
    for task in golden.TASKS:
        lengths = (~np.isnan(want[task][:, :, 0])).sum(axis=1)
        assert (lengths >= 15).sum() >= 4  # episodes that go somewhere (a turn's hard start may end one early)
        np.testing.assert_allclose(got[task], want[task], rtol=0, atol=1e-12, err_msg=task)


def test_a_behaviour_moves_the_robot_in_its_cycle_and_a_network_a_cycle_later():
    """JBotEvolver's behaviours set the wheels themselves (docs/simulator.md, "behaviours set the wheels
    themselves"): Follow Wall drives 1 cm in the very first cycle; when the network takes over, the first cycle
    moves with the actuator's last network command (none yet: the robot stands), then each cycle with the
    network's command of the cycle before."""
    from hevo.controller.ctrnn import Layout
    from hevo.controller.preprogrammed import FollowWall
    from hevo.controller.program import KIND_ARBITRATOR, KIND_PRIMITIVE, Node, compile_program

    # the arbitrator's one hidden neuron excites itself from 0 towards 10: its output 0 (Follow Wall) wins at
    # first, output 1 (the network) once sigma(y) passes 0.75
    arb = np.zeros(Layout(1, 1, 2).genome_length)  # Win, Whh, b_h, tau, Who (2), bo (2)
    arb[1], arb[3] = 10.0, -2.0  # self weight; tau 1 (rate 0.2)
    arb[4], arb[5], arb[6], arb[7] = -20.0, 20.0, 15.0, -15.0
    net = Node("net", KIND_PRIMITIVE, [0], 1, params=constant_genome(0.75, 0.75, n_in=1, hidden=1))
    root = Node("root", KIND_ARBITRATOR, [0], 1, children=[FollowWall().node("fw"), net], params=arb)
    batch = arena([], (0.0, 0.0, 0.0))
    out, rec = simulate(np.zeros((1, 0)), batch, program=compile_program(root), steps=12, params=QUIET, record=1)
    step = np.diff(np.concatenate([[0.0], rec.poses[0, :, 0]]))
    leaves = rec.leaves[0]
    first_net = int(np.argmax(leaves == 2))
    assert leaves[0] == 1 and first_net > 1 and (leaves[first_net:] == 2).all(), leaves
    assert step[:first_net] == pytest.approx(0.1 * DT)  # Follow Wall: 0.1 m/s from the first cycle
    assert step[first_net] == 0.0  # the actuator holds no network command yet
    assert step[first_net + 1 :] == pytest.approx(0.5 * 0.1 * DT)  # the network's 0.75: 0.05 m/s, a cycle late
