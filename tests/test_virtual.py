"""End to end over a real pseudo-terminal: `hevo offboard` drives `hevo virtual-epuck` (pymunk) with the trained
hybrid T-maze; fault injection (link dropped, replies delayed, bytes corrupted) ends with the virtual robot's
motors stopped and the runner's exit clean."""

import json
import os
import select
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hevo.exits import ExitCode

ROOT = Path(__file__).resolve().parents[1]
HYBRID = ROOT / "examples" / "tmaze-hybrid" / "tree.yaml"


def virtual(*args):
    p = subprocess.Popen([sys.executable, "-m", "hevo.cli", "virtual-epuck", *args], stdout=subprocess.PIPE,
                         text=True, cwd=ROOT)  # fmt: skip
    return p, p.stdout.readline().strip()


def offboard(path, *args, duration=6.0):
    return subprocess.run([sys.executable, "-m", "hevo.cli", "offboard", str(HYBRID), "--port", path, "--duration",
                           str(duration), "--period", "0.002", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=120)  # fmt: skip


def outcome(p):
    out, _ = p.communicate(timeout=30)
    return json.loads(out.strip().splitlines()[-1])


def test_offboard_drives_the_virtual_epuck_to_the_correct_arm():
    solved = []
    for config in (1, 2, 3):  # light combinations; the controller (like the paper's) is not perfect on all
        p, path = virtual("--env", "solve-maze", "--seed", "0", "--config", str(config))
        r = offboard(path)
        assert r.returncode == 0, r.stdout + r.stderr
        o = outcome(p)
        assert o["speeds"] == [0, 0] and o["cycles"] > 500
        solved.append(o["status"] == "solved")
    assert any(solved), solved


def test_a_dropped_link_leaves_the_motors_stopped_and_the_runner_exits_cleanly():
    p, path = virtual("--env", "solve-maze", "--drop-after", "20")
    r = offboard(path, duration=20)
    o = outcome(p)
    assert o["speeds"] == [0, 0] and "link dropped after 20 cycles; motors stopped" in o["events"]
    assert r.returncode == ExitCode.LINK_LOST and "link lost" in r.stderr + r.stdout and "Traceback" not in r.stderr


def test_delayed_and_corrupted_replies_end_cleanly_with_the_motors_stopped():
    p, path = virtual("--env", "solve-maze", "--delay-ms", "700")  # later than the runner's 0.5 s timeout
    r = offboard(path, duration=3)
    o = outcome(p)
    assert r.returncode in (0, ExitCode.LINK_LOST) and "Traceback" not in r.stderr
    assert r.returncode == ExitCode.LINK_LOST or " 0 reconnects" not in r.stderr, r.stderr
    assert o["speeds"] == [0, 0]
    p, path = virtual("--env", "solve-maze", "--corrupt-every", "7")
    r = offboard(path, "--protocol", "epuck1-ascii", duration=2)
    o = outcome(p)
    assert r.returncode in (0, ExitCode.LINK_LOST) and "Traceback" not in r.stderr, r.stderr
    assert "reconnects" in r.stdout + r.stderr or r.returncode == ExitCode.LINK_LOST
    assert o["speeds"] == [0, 0]


def read_within(fd, seconds=5.0) -> bytes:
    ready, _, _ = select.select([fd], [], [], seconds)
    assert ready, "no reply"
    time.sleep(0.05)
    return os.read(fd, 1024)


def test_virtual_epuck_answers_ascii_and_unknown_commands():
    p, path = virtual("--env", "solve-maze")
    fd = os.open(path, os.O_RDWR | os.O_NOCTTY)  # already a raw line: the virtual e-puck set it up
    assert b"WELCOME" in read_within(fd)
    os.write(fd, b"X\r")
    assert read_within(fd) == b"z,Command not found\r\n"
    os.write(fd, b"N\r")
    line = read_within(fd).decode()
    assert line.startswith("n,") and len(line.strip().split(",")) == 9
    os.close(fd)
    o = outcome(p)
    assert o["cycles"] == 0


def test_transfer_check_compares_the_two_physics_on_the_same_samples():
    from click.testing import CliRunner

    from hevo.cli import main

    r = CliRunner().invoke(main, ["transfer-check", str(HYBRID), "--samples", "3", "--json"])
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)["rows"]
    assert [row["config"] for row in rows] == [0, 1, 2, 3] and all(row["samples"] == 3 for row in rows)
    assert all(0.0 <= row["batched"] <= 1.0 and 0.0 <= row["pymunk"] <= 1.0 for row in rows)
    assert sum(row["pymunk"] for row in rows) > 0, "the trained controller transfers to the second physics"
    r = CliRunner().invoke(main, ["transfer-check", str(ROOT / "examples" / "cleaning" / "tree.yaml")])
    assert r.exit_code == 2 and "has no doors, buttons or dust" in r.output


def test_transfer_check_follows_a_task_in_phases():
    from click.testing import CliRunner

    from hevo.cli import main

    r = CliRunner().invoke(main, ["transfer-check", str(ROOT / "examples" / "rescue" / "tree.yaml"), "--samples", "1",
                                  "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)["rows"]
    assert len(rows) == 4 and all(len(row["batched_reached"]) == len(row["pymunk_reached"]) == 2 for row in rows)
    assert all(row["pymunk_reached"][0] >= row["pymunk_reached"][1] >= row["pymunk"] for row in rows)
    assert sum(row["pymunk_reached"][0] for row in rows) > 0, "Exit Room leaves the room in pymunk too"


def test_the_virtual_robot_stops_at_walls_instead_of_passing_through():
    import numpy as np

    from hevo.robot.virtual import VirtualEpuck
    from hevo.sim.kernel import SimParams
    from hevo.sim.world import REGION_NEUTRAL, SampleBuilder

    b = SampleBuilder()  # a closed 0.6 m box
    rects = np.array([(-0.4, -0.4, 0.4, -0.3), (-0.4, 0.3, 0.4, 0.4), (-0.4, -0.4, -0.3, 0.4), (0.3, -0.4, 0.4, 0.4)])
    b.add(rects=rects, start=(0.0, 0.0, 0.3), goal=(1.0, 1.0), goal_dist=1.0, region_geom=(-1, -1, 2, 2),
          region_labels=np.full((1, 1), REGION_NEUTRAL, np.int8), region_outside=REGION_NEUTRAL,
          ir_rows=np.zeros(4, np.int64), ir_offsets=np.zeros(4), seed=1, cfg=0)  # fmt: skip
    robot = VirtualEpuck(b.build(), 0, SimParams(end_on_collision=False), seed=1)
    inside = []
    for t in range(400):  # full speed ahead, then a slow arc: into the walls and along them
        robot.step(1000, 1000) if t < 200 else robot.step(900, 700)
        x, y = robot.body.position
        inside += [t for x0, y0, x1, y1 in rects if x0 < x < x1 and y0 < y < y1]
    assert robot.out.collisions > 100, "the robot was pressed against a wall"
    assert not inside, f"the robot's centre entered a wall at cycles {inside[:5]}"


@pytest.mark.parametrize("protocol", ["epuck1-ascii", "epuck2"])
def test_the_other_protocols_drive_the_virtual_epuck_too(protocol):
    p, path = virtual("--env", "solve-maze", "--config", "1")
    r = offboard(path, "--protocol", protocol, duration=2)
    assert r.returncode == 0, r.stdout + r.stderr
    o = outcome(p)
    assert o["cycles"] > 50 and o["speeds"] == [0, 0]


def test_the_found_teammate_trails_the_robot_when_only_speeds_arrive():
    """Served over the line nobody reads the near-robot sensor; the world still senses it for the teammate."""
    from hevo.robot.virtual import VirtualEpuck

    robot = VirtualEpuck.for_task("return-to-room", seed=2)  # starts beside its teammate
    start = robot.teammate.copy()
    for _ in range(40):
        robot.step(300, 300)
    assert robot.near_seen
    moved = float(((robot.teammate - start) ** 2).sum() ** 0.5)
    assert moved > 0.02, "the teammate followed the robot's trail"


def test_offboard_ends_when_the_virtual_epuck_reports_the_episodes_end(tmp_path):
    """virtual-epuck --outcome writes the episode's outcome as it ends; offboard --until-outcome stops there,
    motors off, long before --duration."""
    done = tmp_path / "outcome.json"
    p, path = virtual("--env", "solve-maze", "--config", "2", "--rules", "hevo-0.1", "--outcome", str(done))
    t0 = time.monotonic()
    r = offboard(path, "--until-outcome", str(done), duration=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert time.monotonic() - t0 < 60
    ended = json.loads(done.read_text())
    assert ended["status"] in ("solved", "wrong-way", "collided")
    said = " ".join((r.stdout + r.stderr).split())
    assert f"the episode ended: {ended['status']}" in said
    o = outcome(p)
    assert o["speeds"] == [0, 0] and o["status"] == ended["status"]
    assert int(said.split(" cycles")[0].split()[-1]) - ended["cycles"] in (0, 1)


@pytest.mark.parametrize("task", ["turn-left", "exit-room", "return-to-room"])
def test_the_virtual_epucks_ir_reads_what_the_simulator_reads_at_the_same_pose(task):
    """Noise off, at each sample's start pose: the raw values the virtual robot reports, turned into inputs as
    the robot's runner turns them (hevo.controller.robot_io), against the batched simulator's inputs (the same
    ray casts and tables, JBotEvolver's under its rules).  They differ only by the robot's integer raw value:
    the avg row is not monotone at its far end (8.75 at 11 cm, 9.41 at 12 cm), so every input below 0.12
    comes back as raw 9, input 0, on the real robot as here.  (The noise: the next test.)"""
    from dataclasses import replace

    import numpy as np

    from hevo.controller.preprogrammed import MoveForward
    from hevo.controller.program import compile_program
    from hevo.controller.robot_io import ir_input, ir_inverse
    from hevo.epuck import IR_INDEX
    from hevo.robot.virtual import VirtualEpuck
    from hevo.sim.kernel import simulate

    still = compile_program(MoveForward(speed=0.5).node("still"))
    diffs = []
    for cfg in range(4):
        robot = VirtualEpuck.for_task(task, seed=3, config=cfg)
        quiet = replace(robot.params, ir_noise=False, wheel_noise=0.0)
        _, rec = simulate(np.zeros((1, 0)), robot.batch, program=still, steps=1, params=quiet, record=1)
        inv = ir_inverse(robot.table)
        robot.params = quiet
        raw = robot.prox()
        got = np.array([ir_input(inv, raw[k]) / 4096 for k in IR_INDEX])
        diffs.append(np.abs(got - rec.sensors[0, 0, :4]))
    diffs = np.concatenate(diffs)
    assert diffs.max() <= 0.12 and diffs.mean() <= 0.02, diffs


@pytest.mark.parametrize("task", ["turn-left", "exit-room", "solve-maze"])
def test_the_virtual_epuck_and_the_kernel_read_the_same_ir_and_the_same_noise(task):
    """One sensor model (hevo.sim.sensors): at each sample's start pose the virtual e-puck's four modelled IR
    sensors read what the batched simulator's read in its first cycle (to the last bits: the two are compiled
    apart), noise off, and, from the episode's generator state after its first draws (the light sensors'
    rows), noise on too."""
    from dataclasses import replace

    import numpy as np

    from hevo.epuck import IR_INDEX
    from hevo.robot.virtual import VirtualEpuck
    from hevo.sim.kernel import ctrnn_program, simulate
    from hevo.sim.light import draw_light_rows
    from hevo.sim.tables import default_light_table

    prog = ctrnn_program([0, 1, 2, 3], 2)  # a zero genome: the robot stands; nothing drawn before the sensors
    noisy = []
    for cfg in range(4):
        robot = VirtualEpuck.for_task(task, seed=5, config=cfg)
        for noise in (False, True):
            params = replace(robot.params, ir_noise=noise)
            _, rec = simulate(
                np.zeros((1, prog.evolve_length)), robot.batch, program=prog, steps=1, params=params, record=1
            )
            state = np.array([robot.batch.seeds[0]], dtype=np.uint64)
            if params.jbot_sensors:
                draw_light_rows(state, default_light_table().ref.shape[0], np.zeros((2, 7)))
            robot.params, robot.ir_rng = params, state
            got = robot.ir_inputs()[list(IR_INDEX)]
            np.testing.assert_allclose(got, rec.sensors[0, 0, :4], rtol=0, atol=1e-12)  # compiled apart: last bits
            noisy.append(got)
    assert any((noisy[i] != noisy[i + 1]).any() for i in range(0, len(noisy), 2))  # the noise did something


@pytest.mark.parametrize("jbot", [False, True])
def test_the_virtual_epuck_senses_lights_as_the_kernel_does(jbot):
    """The virtual e-puck's light readings and the IR they raise are the kernel's (hevo.sim.light), at a pose
    where the right light sensor sees a light: both light models, noise off."""
    from dataclasses import replace

    import numpy as np
    from conftest import QUIET, arena

    from hevo.epuck import IR_INDEX
    from hevo.robot.virtual import VirtualEpuck
    from hevo.sim.kernel import ctrnn_program, simulate
    from hevo.sim.world import ROBOT_RADIUS

    params = replace(QUIET, jbot_sensors=jbot, light_cone_deg=22.5 if jbot else 45.0)
    batch = arena([], (0.0, 0.3, np.pi / 2), lights=[(ROBOT_RADIUS + 0.02, 0.3)])
    prog = ctrnn_program([0, 1, 2, 3], 2)
    _, rec = simulate(np.zeros((1, prog.evolve_length)), batch, program=prog, steps=2, params=params, record=1)
    robot = VirtualEpuck(batch, 0, params)  # a zero genome stands still: the virtual robot gets (0, 0)
    for t in range(2):  # JBotEvolver's boost comes from the light sensors' last cycle: look at two
        robot.sense()
        assert robot.light_now.tolist() == rec.sensors[0, t, 4:6].tolist() and robot.light_now[1] == 1.0
        np.testing.assert_allclose(robot.ir_now[list(IR_INDEX)], rec.sensors[0, t, :4], rtol=0, atol=1e-12)
        amb = robot.ambient()
        assert amb[2] < 3600 and amb[5] > 3900  # the right sensor's ambient falls
        robot.step(0, 0)
    assert rec.sensors[0, 1, 2] > 0.0  # the boost on the lateral IR across (light_ir_crossed)
