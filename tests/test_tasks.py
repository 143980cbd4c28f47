"""Maze files, arenas, fitness functions and termination."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import QUIET, constant_genome, outcomes, run_one

from hevo.controller.ctrnn import Layout
from hevo.evaluate import keyed
from hevo.pipeline import Resolver, read_result
from hevo.sim.kernel import simulate
from hevo.sim.world import COLLIDED, REACHED_GOAL, ROBOT_RADIUS, TIME_EXPIRED, WRONG_WAY
from hevo.tasks import TASKS
from hevo.tasks.fitness import f_exit_room, f_maze, path_progress
from hevo.tasks.maze import WALL, first_turn, load_maze, maze_configs, shipped_mazes, turns_beside_straight_way
from hevo.tree import load_tree


def test_f_maze_cases():
    out = outcomes(
        status=[REACHED_GOAL, COLLIDED, WRONG_WAY, TIME_EXPIRED], steps=[250, 10, 10, 1000],
        final_dist=[0.0, 0.6, 0.3, 0.1],
    )  # fmt: skip
    f = f_maze(out, np.full(4, 1.2), 1000)
    assert f == pytest.approx([1.75, (1.2 - 0.6) / 3.6, (1.2 - 0.3) / 3.6, 0.0])
    # JBotEvolver's: the arrival cycle counted from 0, progress / 3 on failure, the progress when time expired
    progress = np.array([1.0, 0.5, 0.25, 0.1])
    assert f_maze(out, np.full(4, 1.2), 1000, progress) == pytest.approx([1.751, 0.5 / 3, 0.25 / 3, 0.1])


def test_path_progress_as_jbotevolver_measures_it():
    # an L-shaped path of three squares 0.3 m apart: 0.6 m long along the squares
    path = np.array([[[0.0, 0.0], [0.0, 0.3], [0.3, 0.3]]] * 4 + [[[0.0, 0.0], [0.0, 0.3], [np.nan, np.nan]]])
    at = np.array([[0.0, 0.0], [0.0, 0.25], [0.3, 0.3], [0.3, 0.0], [0.0, 0.1]])
    got = path_progress(at, path)
    # at the start: nearest square 0, scored from square 1 (0.3 to go from there + 0.3 to reach it) -> 0;
    # at (0, 0.25): nearest square 1, scored from square 2: 0 + hypot(0.3, 0.05);
    # on the destination: 1; at (0.3, 0): squares 0 and 2 equally near, the first taken, so scored from square 1
    # (0.3 to go from there + hypot(0.3, 0.3) to reach it);
    # a two-square path (NaN-padded), at (0, 0.1): from its destination, 0.2 away of 0.3
    want = [0.0, (0.6 - np.hypot(0.3, 0.05)) / 0.6, 1.0, (0.6 - 0.3 - np.hypot(0.3, 0.3)) / 0.6, (0.3 - 0.2) / 0.3]
    assert got == pytest.approx(want)


def test_f_exit_room_cases():
    out = outcomes(status=[REACHED_GOAL, TIME_EXPIRED], steps=[100, 1000], min_dist=[0.0, 0.2])
    assert f_exit_room(out, np.full(2, 0.5), 1000) == pytest.approx([5.9, 0.6])


@pytest.mark.parametrize("name", shipped_mazes())
def test_every_shipped_maze_parses(name):
    m = load_maze(name)
    assert len(m.cells) > 0 and m.wall_segments().shape[1] == 4


def test_double_t_maze_geometry():
    t = TASKS["solve-maze"]()
    b = t.samples([keyed(0, 9, k) for k in range(4)], [0, 1, 2, 3])
    assert t.n_configs == 4
    assert np.all(np.abs(b.start[:, 0]) <= 0.05) and np.all(np.abs(b.start[:, 1] + 1.5) <= 0.1)
    assert np.all(np.abs(np.degrees(b.start[:, 2]) - 90) <= 20)
    goals = {tuple(np.round(g / 0.3)) for g in b.goal}
    assert goals == {(3.0, 1.0), (3.0, -3.0), (-3.0, 1.0), (-3.0, -3.0)}
    assert np.all(np.diff(b.light_start) == 2)  # two lights per light combination


def test_turns_take_path_0_of_each_of_the_ten_mazes_as_jbotevolver():
    """left_primitive.conf's `numberofmazes=10, numberofdifferentsamples=1`: TMazeEnvironment builds sample k in
    maze leftturn(k mod 10) along its first S line only, in evolution and in post-evaluation."""
    for name in ("turn-left", "turn-right"):
        t = TASKS[name]()
        names = [(c.maze.name.removesuffix("-mirror"), c.path) for c in t.configs]
        assert names == [(f"leftturn{i}", 0) for i in range(10)]
        assert t.train_configs == t.posteval_configs == list(range(10))
    two = [c.maze.name for c in maze_configs([f"leftturn{i}" for i in range(10)]) if c.path == 1]
    assert two == ["leftturn2", "leftturn3", "leftturn5", "leftturn6", "leftturn7"]  # the second paths left out


def test_turn_right_is_the_mirror_of_turn_left():
    left, right = TASKS["turn-left"](), TASKS["turn-right"]()
    assert left.n_configs == right.n_configs == 10
    lm, rm = left.configs[0].maze, right.configs[0].maze
    assert np.array_equal(lm.cells[:, 0], -rm.cells[:, 0])


def mirrored_genome(genome: np.ndarray, layout: Layout) -> np.ndarray:
    """The CTRNN that sees and drives side for side the other way: inputs and the two wheels swapped."""
    g = np.array(genome, dtype=np.float64)
    p = layout.decode(g)  # views into g
    p["w_in"][:] = p["w_in"][:, ::-1].copy()
    p["w_out"][:] = p["w_out"][::-1].copy()
    p["b_out"][:] = p["b_out"][::-1].copy()
    return g


def test_turn_right_runs_as_the_mirror_of_turn_left():
    # Noise off, a Turn Left network in its ten mazes and its mirror image in Turn Right's (the same mazes
    # mirrored, the start pose and each sensor's IR row and gain offset mirrored too) must drive mirrored
    # trajectories: the simulator has no handedness.  The networks: the shipped Turn Left, and the one evolved on
    # all fifteen paths before (recorded in tests/data/jbotevolver-d9539d0.npz), which also fails some samples
    from tools.jbot_compare import DATA

    tree = load_tree(Path(__file__).resolve().parents[1] / "examples" / "rescue-fig4" / "tree.yaml")
    res = Resolver(tree)
    left, right = res.subject("turn-left"), res.subject("turn-right")
    assert left.config.input_ids == right.config.input_ids  # [front right, right, left, front left]
    n = 4 * left.task.n_configs
    keys, cfgs = [keyed(11, 0, k) for k in range(n)], [k % left.task.n_configs for k in range(n)]
    bl, br = left.task.samples(keys, cfgs), right.task.samples(keys, cfgs)
    br.start[:] = np.c_[-bl.start[:, 0], bl.start[:, 1], np.pi - bl.start[:, 2]]
    br.ir_rows[:], br.ir_offsets[:] = bl.ir_rows[:, ::-1], bl.ir_offsets[:, ::-1]
    params = replace(left.task.sim_params(), wheel_noise=0.0, ir_noise=False, jbot_compat=left.config.ctrnn.jbot_compat)
    assert params.end_on_collision

    def run(subject, g, batch):
        out, _ = simulate(g[None, :], batch, program=subject.program, steps=subject.config.max_steps, params=params,
                          ir_table=subject.task.ir_table)  # fmt: skip
        return out, subject.task.fitness(out, batch, subject.config.max_steps)

    statuses = set()
    for genome in (np.asarray(read_result(tree, "turn-left")["genome"]), np.load(DATA)["turn-left/0/0/genome"]):
        ol, fl = run(left, genome, bl)
        orr, fr = run(right, mirrored_genome(genome, Layout(4, left.config.hidden, 2)), br)
        statuses |= set(ol.status)
        np.testing.assert_array_equal(orr.status, ol.status)
        np.testing.assert_array_equal(orr.steps, ol.steps)
        np.testing.assert_allclose(orr.final_xy, ol.final_xy * [-1, 1], atol=1e-6)
        np.testing.assert_allclose(fr, fl, atol=1e-6)
    assert len(statuses) > 1  # samples solved and failed: the comparison covers both endings


@pytest.mark.parametrize("name", sorted(TASKS))
def test_start_poses_are_free(name):
    t = TASKS[name]()
    b = t.samples([keyed(5, 0, k) for k in range(40)], [k % t.n_configs for k in range(40)])
    for s in range(b.size):
        x, y, _ = b.start[s]
        for r in b.rects[b.rect_start[s] : b.rect_start[s + 1]]:
            cx, cy = np.clip(x, r[0], r[2]), np.clip(y, r[1], r[3])
            assert np.hypot(x - cx, y - cy) >= ROBOT_RADIUS


def test_driving_straight_up_the_corridor_reaches_no_goal_in_the_t_maze():
    # a straight-driving robot in the double T-maze hits the top wall of the first junction
    t = TASKS["solve-maze"]()
    b = t.samples([keyed(1, 0, 0)], [0])
    b.start[0] = (0.0, -1.5, np.pi / 2)
    p = replace(QUIET, end_on_collision=True)
    out, _ = run_one(constant_genome(0.95, 0.95), b, steps=1000, params=p)
    assert out.status[0] == COLLIDED
    # JBotEvolver's f_maze along path 0 (cells (0,-5) up to (0,-1), right to (3,-1), up to (3,1)): 9 cells long;
    # the robot stopped below the junction's top wall, nearest the junction cell, so it is scored from the next
    # cell on, 4 cells from the end
    s, (x, y) = b.cell[0], out.final_xy[0]
    assert x == pytest.approx(0.0, abs=1e-6) and y == pytest.approx(-s / 2 - WALL / 2 - ROBOT_RADIUS, abs=0.01)
    progress = (9 * s - (4 * s + np.hypot(x - s, y + s))) / (9 * s)
    assert t.fitness(out, b, 1000)[0] == pytest.approx(progress / 3)
    hevo01 = TASKS["solve-maze"](t.Opts(rules="hevo-0.1"))  # the straight distance to the destination
    assert hevo01.fitness(out, b, 1000)[0] == pytest.approx((b.goal_dist[0] - out.final_dist[0]) / (3 * b.goal_dist[0]))


def test_leaving_the_path_is_a_wrong_way():
    # leftturn3 path 1 heads east; driving west instead enters the other arm
    t = TASKS["turn-left"](TASKS["turn-left"].Opts(mazes=["leftturn3"]))  # both its paths
    cfg = next(i for i, c in enumerate(t.configs) if c.maze.name == "leftturn3" and c.path == 1)
    b = t.samples([keyed(1, 0, 0)], [cfg])
    b.start[0] = (0.0, -1.5, np.pi)
    out, _ = run_one(constant_genome(0.9, 0.9), b, steps=300)
    assert out.status[0] == WRONG_WAY


def test_exit_room_is_found_by_driving_through_the_exit():
    t = TASKS["exit-room"]()
    b = t.samples([keyed(3, 0, 0)], [0])
    gx, gy = b.goal[0]
    heading = np.arctan2(gy, gx)
    b.start[0] = (0.0, 0.0, heading)
    b.rects[b.rect_start[0] + 5 :] = 50.0  # move the boxes far away
    out, _ = run_one(constant_genome(0.9, 0.9), b, steps=1000)
    assert out.status[0] == REACHED_GOAL
    assert t.solved(out)[0]
    assert t.fitness(out, b, 1000)[0] > 5.0


def _rescue_room_centre(b, k: int) -> tuple[float, float]:
    """Sample k's room centre in the rescue arena: from its bottom wall (the lowest rectangle, spanning the
    room and both side walls) and its left wall (up to the top wall's outer edge)."""
    rects = b.rects[b.rect_start[k] : b.rect_start[k + 1]]
    bottom = rects[np.argmin(rects[:, 1])]
    left = next(r for r in rects if r[0] == bottom[0] and r[1] == bottom[1] and r[2] < bottom[2])
    y_top = left[3] - WALL  # its outer edge is the top wall's, one wall thick
    return (bottom[0] + bottom[2]) / 2, (bottom[3] + y_top) / 2


@pytest.mark.parametrize("task", ["exit-room", "rescue"])
def test_the_robot_starts_near_the_rooms_centre_as_jbotevolver_puts_it(task):
    """ClutteredMazeEnvironment: the centre + U(-0.05, 0.05) m, widened while it would touch a box; any heading;
    f_exit_room's D from the start.  hevo 0.1 drew the start anywhere in the room."""
    t = TASKS[task]()
    b = t.samples([keyed(5, k, 0) for k in range(200)], [0] * 200)
    if task == "exit-room":
        centre = np.zeros((200, 2))
        assert np.allclose(b.goal_dist, np.hypot(*(b.goal - b.start[:, :2]).T))
    else:  # the room's interior: the x and y range of the rescue's first phase region below the maze
        centre = np.array([_rescue_room_centre(b, k) for k in range(200)])
    off = np.abs(b.start[:, :2] - centre)
    assert (off <= 0.05 + 1e-12).all(axis=1).mean() > 0.9 and off.max() < 0.5
    assert np.ptp(b.start[:, 2]) > 5.0  # headings all round
    old = TASKS[task](t.Opts(rules="hevo-0.1")).samples([keyed(5, k, 0) for k in range(200)], [0] * 200)
    assert (np.abs(old.start[:, :2] - centre) > 0.15).any(axis=1).mean() > 0.5


def _before_turn(batch, base, k, conf):
    """How far before its first turn's cell centre sample k starts, on the path's jitter-free approach."""
    cells = conf.maze.cells[list(conf.maze.paths[conf.path])]
    d = cells[1] - cells[0]
    turn = first_turn(conf.maze, conf.maze.paths[conf.path])
    if turn is None:  # starts at its turn (or never turns): the file's start
        return None
    s = batch.cell[k]
    return np.dot(cells[turn] * s - (batch.start[k, :2] - (base.start[k, :2] - cells[0] * s)), d)


@pytest.mark.parametrize("name", ["turn-left", "turn-right"])
def test_turn_approach_starts_the_robot_close_to_its_turn_and_free(name):
    T = TASKS[name]
    seeds, cfgs = [keyed(6, 0, k) for k in range(45)], [k % 10 for k in range(45)]
    base = T(T.Opts(rules="hevo-0.1")).samples(seeds, cfgs)  # facing the path's first step, as with an approach
    near = T(T.Opts(turn_approach=[0.05, 0.25])).samples(seeds, cfgs)
    assert np.allclose(near.start[:, 2], base.start[:, 2])
    moved = 0
    for k in range(near.size):
        conf = T().configs[cfgs[k]]
        cells = conf.maze.cells[list(conf.maze.paths[conf.path])]
        d = cells[1] - cells[0]
        step = near.start[k, :2] - base.start[k, :2]
        before = _before_turn(near, base, k, conf)
        if before is None:
            assert np.allclose(step, 0)
            continue
        moved += 1
        # along the approach; the jitter-free start would lie 5-25 cm before the turn cell's centre
        assert np.allclose(step - np.dot(step, d) * d, 0) and np.dot(step, d) >= -1e-12
        assert 0.05 - 1e-9 <= before <= 0.25 + 1e-9
        x, y, _ = near.start[k]
        for r in near.rects[near.rect_start[k] : near.rect_start[k + 1]]:
            cx, cy = np.clip(x, r[0], r[2]), np.clip(y, r[1], r[3])
            assert np.hypot(x - cx, y - cy) >= ROBOT_RADIUS
    assert moved >= 20


@pytest.mark.parametrize("name", ["turn-left", "turn-right", "follow-wall", "solve-maze"])
def test_mazes_start_facing_up_as_jbotevolver_starts_them(name):
    """JBotEvolver turns the robot to orientation=90 in every maze: in two turn mazes (leftturn8, 9) it faces its
    first step's opposite (a dead end or the way it must not go), in four (leftturn3-6) a side wall; the paths
    that lead up start exactly as when facing the first step."""
    T = TASKS[name]
    n = T().n_configs
    seeds, cfgs = [keyed(6, 1, k) for k in range(6 * n)], [k % n for k in range(6 * n)]
    up, along = T().samples(seeds, cfgs), T(T.Opts(rules="hevo-0.1")).samples(seeds, cfgs)
    assert (np.abs(np.degrees(up.start[:, 2]) - 90) <= 20 + 1e-9).all()
    assert np.allclose(up.start[:, :2], along.start[:, :2])
    first = []
    for k, c in enumerate(cfgs):
        conf = T().configs[c]
        d = conf.maze.cells[conf.maze.paths[conf.path][1]] - conf.maze.cells[conf.maze.paths[conf.path][0]]
        first.append(tuple(int(v) for v in d))
        jitter = np.degrees(along.start[k, 2] - np.arctan2(d[1], d[0]))
        assert np.isclose(np.degrees(up.start[k, 2]) - 90, np.angle(np.exp(1j * np.radians(jitter)), deg=True))
    ups = np.array([f == (0, 1) for f in first])
    assert np.array_equal(up.start[ups], along.start[ups])
    if name.startswith("turn"):
        assert sum(first[c] == (0, -1) for c in range(n)) == 2  # facing away from the way to go
        assert sum(first[c][1] == 0 for c in range(n)) == 4  # facing a side wall
    else:
        assert ups.all()


@pytest.mark.parametrize("name", ["turn-left", "turn-right"])
def test_side_turn_approach_starts_side_openings_closer_than_the_other_turns(name):
    T = TASKS[name]
    mazes = ["leftturn3", "leftturn2:1", "leftturn8", "inverse0:0", "inverse2:0"]
    # negative: past the centre, where a parent passing the opening may choose the turn only
    task = T(T.Opts(mazes=mazes, turn_approach=[0.2, 0.25], side_turn_approach=[-0.05, 0.05]))
    # a side opening beside a straight way on: inverse0:0, inverse2:0 and leftturn8; a wall ahead at the others
    assert [turns_beside_straight_way(c) for c in task.configs] == [False, False, False, True, True, True]
    seeds, cfgs = [keyed(7, 0, k) for k in range(24)], [k % 6 for k in range(24)]
    base = T(T.Opts(mazes=mazes, rules="hevo-0.1")).samples(seeds, cfgs)  # facing the first step, as these
    near = task.samples(seeds, cfgs)
    moved, past = 0, False
    for k in range(near.size):
        conf = task.configs[cfgs[k]]
        lo, hi = (-0.05, 0.05) if turns_beside_straight_way(conf) else (0.2, 0.25)
        before = _before_turn(near, base, k, conf)
        if before is None:
            assert np.allclose(near.start[k], base.start[k])
            continue
        moved += 1
        assert lo - 1e-9 <= before <= hi + 1e-9
        past |= before < 0
    assert moved >= 16 and past


def test_a_maze_entry_may_name_one_path():
    T = TASKS["turn-left"]
    task = T(T.Opts(mazes=["leftturn2:0", "leftturn3", "inverse0:1"]))
    assert [(c.maze.name, c.path) for c in task.configs] == [
        ("leftturn2", 0),
        ("leftturn3", 0),
        ("leftturn3", 1),
        ("inverse0", 1),
    ]
    with pytest.raises(ValueError, match=r"'leftturn2:7': maze 'leftturn2' has 2 path\(s\)"):
        T(T.Opts(mazes=["leftturn2:7"]))


@pytest.mark.parametrize(("side_openings", "status"), [("neutral", COLLIDED), ("wrong", WRONG_WAY)])
def test_follow_wall_side_openings_option(side_openings, status):
    # corridor1 has one-cell alcoves on both sides; drive from the corridor straight into the east one at row -4
    t = TASKS["follow-wall"](TASKS["follow-wall"].Opts(mazes=["corridor1"], side_openings=side_openings))
    b = t.samples([keyed(2, 0, 0)], [0])
    cs = b.cell[0]
    b.start[0] = (0.0, -4 * cs, 0.0)
    out, _ = run_one(constant_genome(0.9, 0.9), b, steps=300, params=replace(QUIET, end_on_collision=True))
    assert out.status[0] == status


@pytest.mark.parametrize("name", sorted(TASKS))
def test_every_task_ends_a_sample_at_the_first_contact(name):
    """Paper §5.2 and §7.1, as JBotEvolver's evaluation functions do: by default every task stops a sample when
    the robot first touches a wall or an obstacle.  Scripted: one robot drives straight into whatever is ahead,
    one curves along the walls (scraping them); the option off, the same robots keep pressing on."""
    task = TASKS[name]()
    assert task.opts.end_on_collision and task.sim_params().end_on_collision
    cfgs = [task.train_configs[k % len(task.train_configs)] for k in range(8)]
    batch = task.samples([keyed(3, 7, k) for k in range(8)], cfgs)
    scripted = np.stack([constant_genome(0.95, 0.95), constant_genome(0.95, 0.75)])
    quiet = replace(task.sim_params(), wheel_noise=0.0, ir_noise=False, jbot_compat=False)
    out, _ = run_one(scripted, batch, steps=3000, params=quiet)
    hit = out.status == COLLIDED
    assert hit.any(), "no scripted robot met a wall"
    assert np.all(out.collisions[hit] == 1), "a sample went on after its first contact"
    assert np.all(out.collisions[~hit] == 0)
    off, _ = run_one(scripted, batch, steps=3000, params=replace(quiet, end_on_collision=False))
    assert not (off.status == COLLIDED).any() and off.collisions.max() > 1


def test_a_colliding_exit_room_sample_scores_half_as_jbotevolver_did():
    task = TASKS["exit-room"]()
    batch = task.samples([keyed(0, 1, k) for k in range(2)], [0, 0])
    out = outcomes(status=[COLLIDED, TIME_EXPIRED], steps=[50, 1000], min_dist=[0.2, 0.2], sample=[0, 1])
    f = task.fitness(out, batch, 1000)
    plain = f_exit_room(out, batch.goal_dist, 1000)
    assert f[0] == pytest.approx(0.5 * plain[0]) and f[1] == pytest.approx(plain[1])


def test_wrong_cells_are_the_other_exits_under_jbotevolvers_rules():
    """TMazeEnvironment's forbidden squares are the last cells of the maze's other paths; hevo 0.1 made every
    cell off the sample's path wrong."""
    from hevo.sim.world import REGION_WRONG

    m = load_maze("tmaze0")
    for rules, expected in (("jbotevolver", 3), ("hevo-0.1", len(m.cells) - len(m.paths[0]))):
        task = TASKS["solve-maze"](TASKS["solve-maze"].Opts(rules=rules))
        b = task.samples([keyed(0, 1, 0)], [0])
        labels = b.region_labels[b.region_start[0] :]
        k = round(b.cell[0] / b.region_geom[0, 2])  # region cells per maze cell (8: JBotEvolver's middle squares)
        nx, ny = b.region_shape[0] // k
        cells = labels.reshape(ny, k, nx, k)[:, k // 2, :, k // 2]  # each maze cell's middle
        assert int((cells == REGION_WRONG).sum()) - (cells.size - len(m.cells)) == expected
