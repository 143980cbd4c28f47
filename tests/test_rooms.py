"""Two rooms (paper §7) on scripted scenarios: the offline push-button opens the doors and advances the clock,
the clean actuator, dust spots (period, at most five, sensors), button sensors, crossings, f_two_rooms, and the
arena's layout."""

import dataclasses

import numpy as np
import pytest
from conftest import outcomes

from hevo.controller.ctrnn import Layout
from hevo.controller.preprogrammed import MoveForward, PushButton, RearmingPushButton
from hevo.controller.program import KIND_ARBITRATOR, KIND_PRIMITIVE, Node, compile_program
from hevo.evaluate import keyed
from hevo.sim.kernel import SimParams, simulate
from hevo.sim.world import REACHED_GOAL, REGION_NEUTRAL, SENSORS, TIME_EXPIRED, SampleBuilder
from hevo.tasks import TASKS
from hevo.tasks.fitness import f_two_rooms
from hevo.tasks.rooms import PATTERNS

QUIET = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False, jbot_compat=False)
TAU_RATE_1 = -7.5912


def arena(rects=(), doors=(), buttons=None, dust=None, areas=None, start=(0.0, 0.0, 0.0), goal_on_doors=False):
    b = SampleBuilder()
    rects = np.asarray(rects, dtype=float).reshape(-1, 4)
    b.add(
        rects=rects, rect_door=np.asarray(doors, bool) if len(doors) else None, start=start, goal=(9.0, 9.0),
        goal_dist=1.0, region_geom=(-100.0, -100.0, 200.0, 200.0), region_labels=np.array([[REGION_NEUTRAL]], np.int8),
        region_outside=REGION_NEUTRAL, buttons=buttons, dust_events=dust, areas=areas, goal_on_doors=goal_on_doors,
        ir_rows=np.zeros(4, int), ir_offsets=np.zeros(4), seed=1, cfg=0,
    )  # fmt: skip
    return b.build()


def push_when_blocked(duration=100, push=None):
    """Drive forward; push the button (hevo 0.1's, or `push`) when the front-left IR reads above 0.5 (at the
    previous step)."""
    lay = Layout(1, 1, 2)
    g = np.zeros(lay.genome_length)
    g[0], g[2], g[3] = 10.0, -5.0, TAU_RATE_1
    g[4:6] = [-4.0, 4.0]
    g[6:8] = [2.0, -2.0]
    push = RearmingPushButton(style="hevo-0.1", duration=duration) if push is None else push
    kids = [MoveForward(speed=0.9).node("go"), push.node("push")]
    return compile_program(Node("arb", KIND_ARBITRATOR, [SENSORS.index("ir_front_left")], 1, kids, params=g))


WALLS = [(-1.0, 0.15, 2.0, 0.2), (-1.0, -0.2, 2.0, -0.15)]
DOOR = (0.5, -0.15, 0.55, 0.15)


def test_push_button_near_a_button_opens_the_doors_and_advances_the_clock():
    batch = arena(WALLS + [DOOR], doors=[False, False, True], buttons=np.array([(0.5, -0.12)]))
    prog = push_when_blocked()
    out, rec = simulate(np.zeros((1, 0)), batch, program=prog, steps=700, params=QUIET, record=1)
    # two presses: after the first, the choice still follows the outputs of the step before the doors opened
    assert out.doors_opened[0] == 2
    x = rec.poses[0, :, 0]
    pushed = int(np.argmax(rec.leaves[0] == 2))
    # the robot stands still for the push's 100 cycles (the clock jumps), then drives through the open door
    assert np.all(x[pushed : pushed + 100] == x[pushed])
    assert rec.leaves[0, pushed : pushed + 100].tolist() == [2] * 100
    assert x[pushed + 201] > x[pushed]
    assert np.nanmax(x) > 0.6 and out.collisions[0] == 0


def test_push_button_far_from_any_button_only_costs_time_and_the_closed_door_blocks():
    batch = arena(WALLS + [DOOR], doors=[False, False, True], buttons=np.array([(-0.8, 0.0)]))
    out, rec = simulate(np.zeros((1, 0)), batch, program=push_when_blocked(50), steps=700, params=QUIET, record=1)
    assert out.doors_opened[0] == 0
    assert np.nanmax(rec.poses[0, :, 0]) < 0.5 - 0.0375 + 1e-9
    assert out.steps[0] == 700  # the clock still ends on time


def test_doors_close_after_forty_seconds():
    batch = arena(WALLS + [DOOR], doors=[False, False, True], buttons=np.array([(0.5, -0.12)]))
    stop = compile_program(
        Node("arb", KIND_ARBITRATOR, [0], 1, [RearmingPushButton(style="hevo-0.1", duration=1).node("push"),
                                     MoveForward(speed=0.5).node("wait")],
             params=np.r_[np.zeros(Layout(1, 1, 2).genome_length - 2), -3.0, 3.0])
    )  # fmt: skip
    # the robot sits 0.1 m before the door: the IR sees it only while it is closed
    params = SimParams(wheel_noise=0.0, ir_noise=False, door_open=40)
    out, rec = simulate(np.zeros((1, 0)), arena(WALLS + [DOOR], [False, False, True], np.array([(0.5, -0.12)]),
                                                start=(0.38, 0.0, 0.0)), program=stop, steps=60, params=params,
                        record=1)  # fmt: skip
    front = rec.sensors[0, :, SENSORS.index("ir_front_left")]
    assert out.doors_opened[0] == 1
    assert front[0] > 0 and front[2:40].max() == 0.0 and front[45:].min() > 0
    del batch


# JBotEvolver's push button (OpenDoorBehavior, TwoRoomsEnvironment.openDoor): a door at x = 0.45..0.5 whose button
# is at (0.5, -0.12), the robot coming from the room beyond it (x > 0.5) or from the corridor's side
JBOT_QUIET_IR = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False, jbot_compat=False, jbot_sensors=True)
ROOM_DOOR = (0.45, -0.3, 0.5, 0.3)


def _corridor(half_width: float) -> list:
    return [(-1.0, half_width, 2.0, half_width + 0.05), (-1.0, -half_width - 0.05, 2.0, -half_width)]


@pytest.mark.parametrize(("half_width", "cost"), [(0.3, 284), (0.1, 325)])
def test_jbotevolvers_push_button_opens_closed_doors_once_and_costs_the_real_robots_time(half_width, cost):
    batch = arena(_corridor(half_width) + [ROOM_DOOR], [False, False, True], np.array([(0.5, -0.12)]),
                  start=(0.9, 0.0, np.pi))  # fmt: skip
    out, rec = simulate(np.zeros((1, 0)), batch, program=push_when_blocked(push=PushButton()), steps=1200,
                        params=JBOT_QUIET_IR, record=1)  # fmt: skip
    leaves, x = rec.leaves[0], rec.poses[0, :, 0]
    pushed = int(np.argmax(leaves == 2))
    # 284 cycles (325 with a lateral IR sensor reading: the walls 6 cm from the body) standing still
    assert np.all(x[pushed : pushed + cost] == x[pushed]) and leaves[pushed : pushed + cost].tolist() == [2] * cost
    side = rec.sensors[0, pushed, [SENSORS.index("ir_right"), SENSORS.index("ir_left")]]
    assert (side.max() > 0) == (cost == 325)
    # a press while the doors are open costs the time again and opens nothing; the robot then drives through
    assert (leaves[pushed + cost :] == 2).any() and out.doors_opened[0] == 1
    assert np.nanmin(x) < 0.4 and out.collisions[0] == 0 and out.steps[0] == 1200


def test_jbotevolvers_push_button_opens_nothing_from_the_corridors_side():
    batch = arena(_corridor(0.3) + [ROOM_DOOR], [False, False, True], np.array([(0.5, -0.12)]), start=(0.1, 0.0, 0.0))
    out, rec = simulate(np.zeros((1, 0)), batch, program=push_when_blocked(push=PushButton(duration=50)), steps=700,
                        params=JBOT_QUIET_IR, record=1)  # fmt: skip
    assert (rec.leaves[0] == 2).any() and out.doors_opened[0] == 0
    assert np.nanmax(rec.poses[0, :, 0]) < 0.45 - 0.0375 + 1e-9


def test_jbotevolvers_doors_stay_open_their_time_after_the_press_has_ended():
    once = compile_program(
        Node("arb", KIND_ARBITRATOR, [0], 1, [PushButton(duration=10).node("push"),
                                              MoveForward(speed=0.5).node("wait")],
             params=np.r_[np.zeros(Layout(1, 1, 2).genome_length - 2), -3.0, 3.0])
    )  # fmt: skip
    params = dataclasses.replace(JBOT_QUIET_IR, door_open=40)
    batch = arena(_corridor(0.3) + [ROOM_DOOR], [False, False, True], np.array([(0.5, -0.12)]),
                  start=(0.62, 0.0, np.pi))  # fmt: skip
    out, rec = simulate(np.zeros((1, 0)), batch, program=once, steps=80, params=params, record=1)
    front = rec.sensors[0, :, SENSORS.index("ir_front_left")]
    # pressed at cycle 0, standing until 9; open for the 40 cycles after, then closed again
    assert out.doors_opened[0] == 1 and front[0] > 0
    assert front[11:49].max() == 0.0 and front[52:].min() > 0
    # the recording shows the doors open from the press to their closing (what `hevo watch` draws)
    open_ = rec.world[0, :, 0]
    assert open_[0] == 0.0 and open_[1:50].all() and not open_[52:].any()


def drive_and_clean():
    """A primitive that drives forward with the clean actuator always on."""
    g = np.zeros(Layout(1, 1, 3).genome_length)
    g[-3:] = [2.0, 2.0, 2.0]
    return compile_program(Node("c", KIND_PRIMITIVE, [0], 1, params=g, n_out=3))


def test_clean_actuator_cleans_a_spot_in_reach_or_stops_the_robot():
    prog = drive_and_clean()
    near = arena(dust=np.array([(0.08, 0.0), (np.nan, np.nan)]))
    out, rec = simulate(np.zeros((1, 0)), near, program=prog, steps=50, params=QUIET, record=1)
    assert out.cleaned[0] == 1
    far = arena(dust=np.array([(0.5, 0.0)]))
    out, rec = simulate(np.zeros((1, 0)), far, program=prog, steps=50, params=QUIET, record=1)
    assert out.cleaned[0] == 0 and np.all(rec.poses[0, :, 0] == 0.0)  # always stopped: nothing in reach


def test_jbotevolvers_clean_actuator_stops_the_robot_when_it_cleans_too():
    prog = drive_and_clean()
    near = arena(dust=np.array([(0.08, 0.0), (np.nan, np.nan)]))
    x = {}
    for stops in (False, True):
        params = dataclasses.replace(QUIET, clean_stops=stops)
        out, rec = simulate(np.zeros((1, 0)), near, program=prog, steps=10, params=params, record=1)
        assert out.cleaned[0] == 1
        x[stops] = rec.poses[0, :, 0]
    # cleaned in cycle 0: the next cycle moves on the network's command, unless the actuator stopped the robot;
    # after that nothing is in reach and both stand
    assert x[False][1] > x[False][0] and x[True][1] == x[True][0]
    assert np.all(x[False][2:] == x[False][1]) and np.all(x[True] == x[True][0])


def test_jbotevolvers_clean_actuator_does_nothing_one_activation_in_twenty():
    prog = drive_and_clean()
    far = arena(dust=np.array([(5.0, 0.0)]))
    params = dataclasses.replace(QUIET, clean_fail=0.05, clean_stops=True)
    out, rec = simulate(np.zeros((1, 0)), far, program=prog, steps=4000, params=params, record=1)
    moving = np.mean(np.diff(rec.poses[0, :, 0]) > 0)  # a failed activation leaves the next cycle's motion
    assert out.cleaned[0] == 0 and 0.035 < moving < 0.065


def test_dust_spots_appear_every_period_at_most_five_in_their_sensor_cones():
    angles = np.radians(45.0 * np.arange(7))
    events = np.stack([0.2 * np.cos(angles), 0.2 * np.sin(angles)], axis=1)
    prog = compile_program(MoveForward(speed=0.5).node("still"))
    out, rec = simulate(np.zeros((1, 0)), arena(dust=events), program=prog, steps=800, params=QUIET, record=1)
    dust = rec.sensors[0, :, SENSORS.index("dust_0") : SENSORS.index("dust_0") + 8]
    want = 1.0 - (0.2 - 0.0375) / 0.3
    assert dust[0].tolist() == pytest.approx([want] + [0.0] * 7)
    assert dust[150].tolist() == pytest.approx([want, want] + [0.0] * 6)
    assert dust[799].tolist() == pytest.approx([want] * 5 + [0.0] * 3)  # the 6th and 7th never appear
    # the recording holds the spots on the floor at every cycle
    spots = rec.world[0, :, 1:].reshape(800, -1, 2)
    on_floor = (~np.isnan(spots[:, :, 0])).sum(axis=1)
    assert on_floor[[0, 99, 100, 150, 799]].tolist() == [1, 1, 2, 2, 5]
    assert np.allclose(spots[799], events[:5])


def test_button_sensors_see_the_nearest_button_in_their_cones():
    prog = compile_program(MoveForward(speed=0.5).node("still"))
    b = np.array([(0.5, 0.0), (-0.2, 0.0)])  # the nearer one is behind the robot: neither sensor sees it
    out, rec = simulate(np.zeros((1, 0)), arena(buttons=b), program=prog, steps=1, params=QUIET, record=1)
    bl, br = SENSORS.index("button_left"), SENSORS.index("button_right")
    assert rec.sensors[0, 0, [bl, br]].tolist() == [0.0, 0.0]
    b = np.array([(0.5, 0.0), (0.2, 0.35)])  # 0.403 m at +60 deg: inside the left cone (30 +- 45) only
    out, rec = simulate(np.zeros((1, 0)), arena(buttons=b), program=prog, steps=1, params=QUIET, record=1)
    assert rec.sensors[0, 0, [bl, br]].tolist() == pytest.approx([1 - np.hypot(0.2, 0.35), 0.0])


def test_crossings_count_moves_between_the_two_rooms():
    areas = np.array([(-1.0, -1.0, -0.1, 1.0), (0.1, -1.0, 1.0, 1.0)])
    prog = compile_program(MoveForward(speed=1.0).node("go"))
    out, _ = simulate(np.zeros((1, 0)), arena(areas=areas, start=(-0.5, 0.0, 0.0)), program=prog, steps=120,
                      params=QUIET)  # fmt: skip
    assert out.crossings[0] == 1


def test_f_two_rooms_cases():
    out = outcomes(steps=[250, 1000], status=[REACHED_GOAL, TIME_EXPIRED], min_dist=[0.0, 0.3])
    assert f_two_rooms(out, np.array([1.0, 1.2]), 1000) == pytest.approx([1 + 10 * 0.75, 0.75])


@pytest.mark.parametrize(
    ("rules", "half_door", "button_y", "wall"), [("jbotevolver", 0.1, 0.25, 0.1), ("hevo-0.1", 0.09, 0.19, 0.0)]
)
def test_two_rooms_arena_layout_and_dust_patterns(rules, half_door, button_y, wall):
    """JBotEvolver's arena (0.1 m walls centred on the drawn sides) and the paper's real one (hevo 0.1's)."""
    task = TASKS["two-rooms"](TASKS["two-rooms"].Opts(rules=rules))
    assert task.train_configs == [0] and task.posteval_configs == [0, 1, 2, 3, 4, 5]
    batch = task.samples([keyed(2, 0, k) for k in range(5)], [1, 2, 3, 4, 5])
    for k, (na, nb) in enumerate(PATTERNS):
        a, b = batch.areas[k]
        start_room = 0 if a[0] <= batch.start[k, 0] <= a[2] else 1
        rooms = batch.areas[k]
        ev = batch.dust_events[k]
        in_start = [(rooms[start_room][0] <= x <= rooms[start_room][2]) for x, _ in ev]
        want = [(i % (na + nb)) < na for i in range(len(ev))]
        assert in_start == want
        assert 0.8 <= a[2] - a[0] + wall <= 1.2 and 0.8 <= b[2] - b[0] + wall <= 1.2
        r = batch.rects[batch.rect_start[k] : batch.rect_start[k + 1]]
        doors = batch.rect_door[batch.rect_start[k] : batch.rect_start[k + 1]]
        assert doors.sum() == 2 and np.allclose(np.abs(r[doors][:, [1, 3]]), half_door)
        # each button on the wall to the right of its door, seen from its room
        assert np.allclose(batch.buttons[k, :, 1], [-button_y, button_y])
    clean = TASKS["clean"]()
    cb = clean.samples([keyed(2, 1, 0)], [0])
    assert not cb.rect_door.any() and np.isnan(cb.buttons).all()


@pytest.mark.parametrize(("rules", "margin"), [("jbotevolver", 0.15), ("hevo-0.1", 0.05)])
def test_dust_falls_and_the_robot_starts_as_far_from_the_walls_as_in_jbotevolver(rules, margin):
    """TwoRoomsEnvironment: 0.2 m inside the centre lines of its 0.1 m walls, 0.15 m from their faces."""
    task = TASKS["clean"](TASKS["clean"].Opts(rules=rules))
    batch = task.samples([keyed(4, k, 0) for k in range(30)], [0] * 30)
    gaps = []
    for k in range(30):
        room = batch.areas[k][0]
        ev = batch.dust_events[k]
        gaps.append(np.minimum.reduce([ev[:, 0] - room[0], room[2] - ev[:, 0], ev[:, 1] - room[1], room[3] - ev[:, 1]]))
    gaps = np.concatenate(gaps)
    assert gaps.min() >= margin - 1e-12 and gaps.min() < margin + 0.01
    # and the robot's start, where it is drawn in the room (not Clean's, near the centre)
    task = TASKS["move-to-button"](TASKS["move-to-button"].Opts(rules=rules))
    batch = task.samples([keyed(4, k, 0) for k in range(60)], [0] * 60)
    starts = []
    for k in range(60):
        a = batch.areas[k]
        room = a[0] if a[0][0] <= batch.start[k, 0] <= a[0][2] else a[1]
        x, y = batch.start[k, :2]
        starts.append(min(x - room[0], room[2] - x, y - room[1], room[3] - y))
    assert min(starts) >= (0.15 if rules == "jbotevolver" else 0.0575) - 1e-12


JBOT_QUIET = SimParams(
    wheel_noise=0.0, ir_noise=False, end_on_collision=False, jbot_compat=False, jbot_sensors=True,
    dust_cone_deg=45.0, button_cone_deg=60.0,
)  # fmt: skip


def test_jbotevolver_dust_and_button_readings_fall_off_with_the_angle_off_the_sensor_axis():
    prog = compile_program(MoveForward(speed=0.5).node("still"))
    d, ang = 0.2, np.radians(30.0)  # a spot 0.2 m from the centre, 30 deg left: dust_0 (0 deg) and dust_1 (45)
    dust = np.array([(d * np.cos(ang), d * np.sin(ang))])
    out, rec = simulate(np.zeros((1, 0)), arena(dust=dust), program=prog, steps=1, params=JBOT_QUIET, record=1)
    got = rec.sensors[0, 0, SENSORS.index("dust_0") : SENSORS.index("dust_0") + 8]
    # LightTypeSensor: (range - d) / range * cos(angle * (pi/2) / 90 deg), the angle off each sensor's axis
    want = [(0.3 - d) / 0.3 * np.cos(np.radians(30.0)), (0.3 - d) / 0.3 * np.cos(np.radians(15.0))] + [0.0] * 6
    assert got.tolist() == pytest.approx(want)
    b = np.array([(0.5, 0.0), (0.2, 0.35)])  # both buttons count; the left sensor's strongest is the nearer one
    out, rec = simulate(np.zeros((1, 0)), arena(buttons=b), program=prog, steps=1, params=JBOT_QUIET, record=1)
    bl, br = SENSORS.index("button_left"), SENSORS.index("button_right")
    ahead = 0.5 * np.cos(np.radians(30.0) * 0.75)  # (1 - 0.5) / 1, 30 deg off either axis; cones of +-60 deg
    near = (1 - np.hypot(0.2, 0.35)) * np.cos((np.arctan2(0.35, 0.2) - np.radians(30.0)) * 0.75)
    assert rec.sensors[0, 0, [bl, br]].tolist() == pytest.approx([max(near, ahead), ahead])


def test_jbotevolvers_lag_buffer_delays_the_dust_and_button_readings_two_cycles():
    angles = np.radians(45.0 * np.arange(7))
    events = np.stack([0.2 * np.cos(angles), 0.2 * np.sin(angles)], axis=1)
    prog = compile_program(MoveForward(speed=0.5).node("still"))
    batch = arena(dust=events, buttons=np.array([(0.5, 0.1)]))
    room = slice(SENSORS.index("dust_0"), SENSORS.index("button_right") + 1)
    logs = []
    for lag in (0, 2):
        params = dataclasses.replace(JBOT_QUIET, room_lag=lag)
        out, rec = simulate(np.zeros((1, 0)), batch, program=prog, steps=300, params=params, record=1)
        logs.append(rec.sensors[0, :, room])
    now, late = logs
    assert now[0].max() > 0 and np.all(late[:2] == 0.0)
    assert np.array_equal(late[2:], now[:-2])


def test_jbotevolvers_room_noise_is_added_then_multiplied():
    """LightTypeSensor adds N(0, 0.01) and clips; ConeTypeSensor then multiplies by 1 + N(0, 0.05), its own
    NOISESTDEV: a still robot's reading of a still spot spreads by sqrt(0.01^2 + (0.05 v)^2)."""
    prog = compile_program(MoveForward(speed=0.5).node("still"))
    params = dataclasses.replace(JBOT_QUIET, room_noise=0.01, room_gain_noise=0.05)
    out, rec = simulate(np.zeros((1, 0)), arena(dust=np.array([(0.1, 0.0)])), program=prog, steps=4000,
                        params=params, record=1)  # fmt: skip
    got = rec.sensors[0, :, SENSORS.index("dust_0")]
    v = (0.3 - 0.1) / 0.3
    assert got.mean() == pytest.approx(v, abs=0.003)
    assert got.std() == pytest.approx(np.hypot(0.01, 0.05 * v), rel=0.08)


def test_fig8s_enter_corridor_crosses_to_the_other_room_from_beside_the_button():
    """The paper reuses Turn Right as Enter Corridor because the button is to the right of each door (§7): handed
    the robot beside the start room's button, facing along the wall to the door, doors open, the Turn Right that
    examples/cleaning-fig8 reuses must cross.  Whether a given run's Turn Right transfers is evolution's outcome,
    not the arena's: the selected run of examples/rescue-fig4 does not, so the tree names one that does (a
    labelled deviation, examples/cleaning-fig8/NOTES.md)."""
    from pathlib import Path

    from hevo.pipeline import Resolver
    from hevo.sim.world import REACHED_GOAL
    from hevo.tree import load_tree

    tree = load_tree(Path(__file__).resolve().parents[1] / "examples" / "cleaning-fig8" / "tree.yaml")
    program = Resolver(tree).program("enter-corridor")
    task = TASKS["change-room"]()
    batch = task.samples([keyed(11, 3, k) for k in range(60)], [0] * 60)
    rects = batch.rects.copy()
    rects[batch.rect_door] += 20.0  # open for good
    start = batch.start.copy()
    jitter = np.random.default_rng(0).uniform(-0.3, 0.3, 60)
    for k in range(60):
        bx, by = batch.buttons[k, 0 if batch.start[k, 0] < 0 else 1]
        side = np.sign(bx)
        start[k] = (bx + side * (0.05 + 0.0375 + 0.03), by, -side * np.pi / 2 + jitter[k])
    b = dataclasses.replace(batch, rects=rects, start=start)
    out, _ = simulate(np.zeros((1, 0)), b, program=program, steps=1000, params=task.sim_params())
    crossed = out.status == REACHED_GOAL
    assert crossed.mean() >= 0.95 and out.collisions.sum() == 0 and out.steps[crossed].max() <= 200
