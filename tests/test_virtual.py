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

from hevo.cli import EXIT_LINK_LOST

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
    assert r.returncode == EXIT_LINK_LOST and "link lost" in r.stderr + r.stdout and "Traceback" not in r.stderr


def test_delayed_and_corrupted_replies_end_cleanly_with_the_motors_stopped():
    p, path = virtual("--env", "solve-maze", "--delay-ms", "700")  # later than the runner's 0.5 s timeout
    r = offboard(path, duration=3)
    o = outcome(p)
    assert r.returncode in (0, EXIT_LINK_LOST) and "Traceback" not in r.stderr
    assert r.returncode == EXIT_LINK_LOST or " 0 reconnects" not in r.stderr, r.stderr
    assert o["speeds"] == [0, 0]
    p, path = virtual("--env", "solve-maze", "--corrupt-every", "7")
    r = offboard(path, "--protocol", "epuck1-ascii", duration=2)
    o = outcome(p)
    assert r.returncode in (0, EXIT_LINK_LOST) and "Traceback" not in r.stderr, r.stderr
    assert "reconnects" in r.stdout + r.stderr or r.returncode == EXIT_LINK_LOST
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
    r = CliRunner().invoke(main, ["transfer-check", str(ROOT / "examples" / "rescue" / "tree.yaml")])
    assert r.exit_code == 2 and "not one yet" in r.output


@pytest.mark.parametrize("protocol", ["epuck1-ascii", "epuck2"])
def test_the_other_protocols_drive_the_virtual_epuck_too(protocol):
    p, path = virtual("--env", "solve-maze", "--config", "1")
    r = offboard(path, "--protocol", protocol, duration=2)
    assert r.returncode == 0, r.stdout + r.stderr
    o = outcome(p)
    assert o["cycles"] > 50 and o["speeds"] == [0, 0]
