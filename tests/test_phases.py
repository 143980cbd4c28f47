"""Tasks in phases (the rescue): phase changes in the kernel, the teammate that follows, derived and monolithic
fitness on hand-built traces, and the rescue arena's layout."""

import numpy as np
import pytest
from conftest import outcomes

from hevo.controller.ctrnn import Layout
from hevo.controller.preprogrammed import MoveForward
from hevo.controller.program import KIND_ARBITRATOR, Node, compile_program
from hevo.evaluate import keyed
from hevo.sim.kernel import SimParams, simulate
from hevo.sim.world import (
    REACHED_GOAL,
    REGION_ADVANCE,
    REGION_GOAL,
    REGION_NEUTRAL,
    REGION_WRONG,
    SENSORS,
    TIME_EXPIRED,
    SampleBuilder,
)
from hevo.tasks import TASKS
from hevo.tasks.fitness import f_derived, f_monolithic

QUIET = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False, jbot_compat=False, teammate_lag=5)


def corridor_of_phases(teammate=(2.5, 0.5)):
    """An open strip of four 1 m cells: phase 0 ends entering cell 1, phase 1 when the teammate is met,
    phase 2 reaches its goal in cell 3."""
    n, a, g = REGION_NEUTRAL, REGION_ADVANCE, REGION_GOAL
    layers = np.array([[[n, a, n, n]], [[n, n, n, n]], [[n, n, n, g]]], dtype=np.int8)
    b = SampleBuilder()
    b.add(
        rects=np.zeros((0, 4)), start=(0.5, 0.5, 0.0), goal=(1.0, 0.5), goal_dist=0.5,
        region_geom=(0.0, 0.0, 1.0, 1.0), region_labels=layers, region_outside=REGION_NEUTRAL,
        waypoints=[(1.0, 0.5), teammate, (3.0, 0.5)], phase_on_near=1, teammate=teammate,
        ir_rows=np.zeros(4, int), ir_offsets=np.zeros(4), seed=1, cfg=0,
    )  # fmt: skip
    return b.build()


def always_second_child():
    """An arbitrator whose outputs favour child 1 from its first step on (child 0 at step 0: all outputs 0)."""
    lay = Layout(1, 1, 2)
    g = np.zeros(lay.genome_length)
    g[-2:] = [-3.0, 3.0]
    kids = [MoveForward(speed=1.0).node("a"), MoveForward(speed=1.0).node("b")]
    return compile_program(Node("arb", KIND_ARBITRATOR, [0], 1, kids, params=g))


def test_phases_advance_by_region_and_by_meeting_the_teammate():
    batch = corridor_of_phases()
    prog = always_second_child()
    valid = np.array([0b10, 0b01, 0b10, 0])
    out, rec = simulate(np.zeros((1, 0)), batch, program=prog, steps=400, params=QUIET, valid=valid, record=1)
    x = rec.poses[0, : out.steps[0], 0]
    assert out.status[0] == REACHED_GOAL and out.phase[0] == 2
    # 0.1 m/s from x = 0.5 after one cycle of latency: x(t) = 0.5 + 0.01 t
    assert x[:5] == pytest.approx([0.5, 0.51, 0.52, 0.53, 0.54])
    first_in_cell1 = int(np.argmax(x >= 1.0))
    assert out.phase_steps[0, 0] == first_in_cell1 + 1
    # the near sensor fires within 0.15 m of the teammate at x = 2.5
    near = rec.sensors[0, : out.steps[0], SENSORS.index("near_robot")]
    first_near = int(np.argmax(near > 0))
    assert x[first_near - 1] == pytest.approx(2.35, abs=0.011)
    assert out.phase_steps[0, 1] == first_near - first_in_cell1
    # once found the teammate trails the robot (lag 5 cycles = 5 cm): the sensor stays on to the end
    assert near[first_near:].min() == 1.0
    assert out.phase_steps[0, :3].sum() == out.steps[0]
    # the root chose child 0 at step 0 only: invalid once in phase 0, then valid; always invalid in phase 1
    assert out.phase_invalid[0, 0] == 1 and out.phase_valid[0, 0] == out.phase_steps[0, 0] - 1
    assert out.phase_valid[0, 1] == 0 and out.phase_invalid[0, 1] == out.phase_steps[0, 1]
    assert out.phase_valid[0, 2] == out.phase_steps[0, 2]
    # the closest approach to each phase's waypoint
    assert out.phase_min_dist[0, 0] == pytest.approx(0.0, abs=0.011)
    assert out.phase_min_dist[0, 1] == pytest.approx(0.14, abs=0.011)  # met at 0.15 m, then one more cycle


def test_a_teammate_that_stays_is_lost_behind_the_robot():
    batch = corridor_of_phases()
    out, rec = simulate(
        np.zeros((1, 0)), batch, program=always_second_child(), steps=400,
        params=SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False, teammate_lag=0), record=1,
    )  # fmt: skip
    near = rec.sensors[0, : out.steps[0], SENSORS.index("near_robot")]
    on = np.flatnonzero(near)
    assert on.size in (30, 31)  # from 2.35 to 2.65 m (0.01 m a cycle), then lost for good
    assert np.all(np.diff(on) == 1)


def test_f_derived_on_hand_built_traces():
    out = outcomes(
        2, steps=[30, 500], phase_steps=[[10, 20, 0, 0], [100, 200, 200, 0]],
        phase_valid=[[8, 15, 0, 0], [100, 150, 200, 0]], phase_invalid=[[2, 5, 0, 0], [0, 50, 0, 0]],
    )  # fmt: skip
    f = f_derived(out, np.array([False, True]), 3, 1000)
    assert f == pytest.approx([(8 - 2) / 10 + (15 - 5) / 20, 1.0 + 0.5 + 1.0 + 0.5])


def test_f_monolithic_on_hand_built_traces():
    d = np.array([[1.0, 2.0, 2.0, 1.0]] * 3)
    out = outcomes(
        3, steps=[1000] * 3, phase=[0, 1, 2], status=[TIME_EXPIRED, TIME_EXPIRED, REACHED_GOAL],
        phase_min_dist=[[0.25, np.nan, np.nan, np.nan], [0.0, 0.5, np.nan, np.nan], [0.0, 0.1, 0.0, np.nan]],
    )  # fmt: skip
    f = f_monolithic(out, d, 3)
    assert f == pytest.approx([0.75, 2.0 + 0.75, 2.0 + 4.0 + 6.0])


def region(batch, s, layer, x, y):
    g = batch.region_geom[s]
    nx, ny = batch.region_shape[s]
    i, j = int(np.floor((x - g[0]) / g[2])), int(np.floor((y - g[1]) / g[3]))
    return batch.region_labels[batch.region_start[s] + layer * nx * ny + j * nx + i]


def test_rescue_arena_layout():
    task = TASKS["rescue"]()
    batch = task.samples([keyed(4, 0, k) for k in range(4)], [0, 1, 2, 3])
    assert batch.n_phases.tolist() == [3] * 4 and batch.phase_on_near.tolist() == [1] * 4
    s = 0.3
    for k in range(4):
        cs = batch.cell[k]
        assert cs == pytest.approx(s, abs=0.011)
        room = (batch.start[k, 0], batch.start[k, 1])
        start_cell = (0.0, -5 * cs)
        assert region(batch, k, 0, *start_cell) == REGION_ADVANCE
        assert region(batch, k, 2, *room) == REGION_GOAL
        assert region(batch, k, 0, *room) == REGION_NEUTRAL
        mate = batch.teammate[k]
        assert region(batch, k, 1, *mate) == REGION_NEUTRAL
        # the three other arm ends are wrong in the maze and on the way back
        ends = [(3 * cs, 1 * cs), (3 * cs, -3 * cs), (-3 * cs, 1 * cs), (-3 * cs, -3 * cs)]
        others = [e for e in ends if np.hypot(e[0] - mate[0], e[1] - mate[1]) > 0.05]
        assert len(others) == 3
        assert all(region(batch, k, 1, *e) == REGION_WRONG for e in others)
        assert all(region(batch, k, 2, *e) == REGION_WRONG for e in others)
        # the door: no rectangle blocks the line from the room's top to the start corridor
        r = batch.rects[batch.rect_start[k] : batch.rect_start[k + 1]]
        door_y = batch.waypoints[k, 0, 1]
        blocking = (r[:, 0] < 0.02) & (r[:, 2] > -0.02) & (r[:, 1] < door_y + 0.2) & (r[:, 3] > door_y - 0.2)
        assert not blocking.any()


@pytest.mark.parametrize("rules", ["jbotevolver", "hevo-0.1"])
def test_rescue_wrong_cells_are_the_other_arm_ends(rules):
    """JBotEvolver's forbidden squares are the other paths' last cells (TMazeEnvironment), so the robot may
    enter the first cell of a wrong arm and come back; hevo 0.1 made every cell off the path wrong."""
    for name in ("rescue", "return-to-room", "rescue-maze"):
        T = TASKS[name]
        batch = T(T.Opts(rules=rules)).samples([keyed(5, 0, k) for k in range(4)], [0, 1, 2, 3])
        phases = {"rescue": (1, 2), "return-to-room": (0,), "rescue-maze": (0,)}[name]
        for k in range(4):
            cs = batch.cell[k]
            x_arm = 3 * cs if k < 2 else -3 * cs  # paths 0, 1 end in the right arms, 2, 3 in the left ones
            y_end, y_other = (1 * cs, -3 * cs) if k % 2 == 0 else (-3 * cs, 1 * cs)
            first_of_other = (x_arm, -2 * cs if y_other < 0 else 0.0)  # the wrong arm's cell next to its junction
            crossing_other = (-x_arm / 3 * 2, -1 * cs)  # the far side's crossing corridor, off the path
            for layer in phases:
                assert region(batch, k, layer, x_arm, y_other) == REGION_WRONG
                want = REGION_NEUTRAL if rules == "jbotevolver" else REGION_WRONG
                assert region(batch, k, layer, *first_of_other) == want
                assert region(batch, k, layer, *crossing_other) == want
                assert region(batch, k, layer, x_arm, y_end) != REGION_WRONG


@pytest.mark.parametrize("rules", ["jbotevolver", "hevo-0.1"])
def test_goal_and_forbidden_squares_are_the_middle_of_their_cells(rules):
    """JBotEvolver counts the robot in a goal or forbidden square when its bounding box meets the middle half of
    the cell: centre within 3/8 of a cell of the cell's centre (11.25 cm), not anywhere in the cell."""
    T = TASKS["solve-maze"]
    batch = T(T.Opts(rules=rules)).samples([keyed(6, 0, k) for k in range(4)], [0, 1, 2, 3])
    for k in range(4):
        cs = batch.cell[k]
        goal = batch.goal[k]
        other = (goal[0], -0.9 if goal[1] > 0 else 0.3)  # the arm across the same junction: forbidden
        other = (other[0] / 0.3 * cs, other[1] / 0.3 * cs)
        for centre, label in ((goal, REGION_GOAL), (other, REGION_WRONG)):
            away = 1 if centre[1] > -0.3 * cs / 0.3 else -1  # from the junction towards the dead end
            deep = (centre[0], centre[1] - away * 0.36 * cs)  # 3/8 is 0.375 of a cell
            shallow = (centre[0], centre[1] - away * 0.40 * cs)
            assert region(batch, k, 0, *centre) == label
            assert region(batch, k, 0, *deep) == label
            assert region(batch, k, 0, *shallow) == (REGION_NEUTRAL if rules == "jbotevolver" else label)


def test_return_to_room_starts_at_an_arm_end_with_the_teammate():
    task = TASKS["return-to-room"]()
    batch = task.samples([keyed(4, 1, k) for k in range(4)], [0, 1, 2, 3])
    assert task.n_configs == 4 and batch.n_phases.tolist() == [1] * 4
    for k in range(4):
        assert np.allclose(batch.teammate[k], batch.start[k, :2])
        # arm ends are 3 cells from the centre line, one cell above or below the crossing corridor
        assert abs(abs(batch.start[k, 0]) - 3 * batch.cell[k]) <= 0.05 + 1e-9
        assert -np.pi <= batch.start[k, 2] <= np.pi
        assert batch.light_start[k + 1] == batch.light_start[k]  # no lights on the way back


@pytest.mark.parametrize("heading", ["out", "in", "both", None])
def test_return_to_room_start_heading(heading):
    T = TASKS["return-to-room"]
    opts = T.Opts() if heading is None else T.Opts(start_heading=heading)
    heading = heading or "in"  # JBotEvolver's inverse start faces the dead end
    batch = T(opts).samples([keyed(4, 2, k) for k in range(40)], [k % 4 for k in range(40)])
    # out of an arm end is towards the crossing corridor: down from the upper arms, up from the lower ones
    out = np.where(batch.start[:, 1] > 0, -np.pi / 2, np.pi / 2)
    off = np.degrees(np.angle(np.exp(1j * (batch.start[:, 2] - out))))
    facing_out = np.abs(off) <= 20 + 1e-9
    facing_in = np.abs(np.abs(off) - 180) <= 20 + 1e-9
    assert (facing_out | facing_in).all()
    want = {"out": facing_out.all(), "in": facing_in.all(), "both": facing_out.any() and facing_in.any()}
    assert want[heading]
    # TMazeEnvironment's inverse start: on the arm's centre line, 0-5 cm back from the end cell's centre (never
    # nearer the dead end, which the robot faces from 11-16 cm), turned one way by 0-20 degrees
    cs = batch.cell
    end_y = np.where(batch.start[:, 1] > 0, 1, -3) * cs
    back = (batch.start[:, 1] - end_y) * np.sign(-batch.start[:, 1])
    assert np.allclose(np.abs(batch.start[:, 0]), 3 * cs)
    assert (back >= 0).all() and (back <= 0.05 + 1e-9).all() and back.std() > 0.01
    turned = np.where(facing_in, np.angle(np.exp(1j * (off - 180) * np.pi / 180)) * 180 / np.pi, off)
    assert (turned >= -1e-9).all() and (turned <= 20 + 1e-9).all() and turned.std() > 3


def test_rescue_maze_starts_past_the_door_facing_the_maze_and_ends_at_the_lit_arm():
    T = TASKS["rescue-maze"]
    task = T(T.Opts(start_depth=[0.02, 0.08], heading_jitter_deg=25.0))
    batch = task.samples([keyed(4, 3, k) for k in range(40)], [k % 4 for k in range(40)])
    full = TASKS["rescue"]().samples([keyed(4, 3, k) for k in range(40)], [k % 4 for k in range(40)])
    assert task.n_configs == 4 and batch.n_phases.tolist() == [1] * 40 and (batch.phase_on_near == -1).all()
    for k in range(40):
        cs = batch.cell[k]
        door_y = (-5 - 0.5) * cs  # the start corridor's bottom edge, where the room's exit is
        assert 0.02 - 1e-9 <= batch.start[k, 1] - door_y <= 0.08 + 1e-9
        assert abs(batch.start[k, 0]) <= 0.05 + 1e-9
        assert abs(np.degrees(batch.start[k, 2]) - 90) <= 25 + 1e-9
        # the same arena and teammate as the whole rescue; the teammate's cell is the goal, the other arms wrong
        assert np.allclose(batch.goal[k], batch.teammate[k]) and np.allclose(batch.teammate[k], full.teammate[k])
        assert region(batch, k, 0, *batch.teammate[k]) == REGION_GOAL
        ends = [(3 * cs, 1 * cs), (3 * cs, -3 * cs), (-3 * cs, 1 * cs), (-3 * cs, -3 * cs)]
        others = [e for e in ends if np.hypot(*(np.array(e) - batch.teammate[k])) > 0.05]
        assert [region(batch, k, 0, *e) for e in others] == [REGION_WRONG] * 3
        assert region(batch, k, 0, 0.0, door_y - 0.2) == REGION_NEUTRAL  # backing into the room ends nothing
        assert batch.light_start[k + 1] - batch.light_start[k] == 2
    assert len({tuple(np.round(t, 1)) for t in batch.teammate}) == 4
