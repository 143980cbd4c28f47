"""`hevo offboard` against a scripted robot on a real pseudo-terminal: the cycle, the log, the motors stopped on
exit, a dropped link retried and then a clean, clear failure."""

import json
import os
import signal
import struct
import subprocess
import threading
import time
import tty
from pathlib import Path

import pytest
from click.testing import CliRunner

from hevo.cli import main
from hevo.exits import ExitCode
from hevo.robot.protocol import neg

ROOT = Path(__file__).resolve().parents[1]
HYBRID = ROOT / "examples" / "rescue" / "tree.yaml"  # a shipped, trained tree


class FakeRobot:
    """Answers the binary protocol with fixed readings and records the speeds it is sent."""

    def __init__(self, drop_after: int | None = None):
        self.master, slave = os.openpty()
        tty.setraw(slave)  # a serial line: no echo, no line discipline
        self.path = os.ttyname(slave)
        self.speeds: list[tuple[int, int]] = []
        self.drop_after = drop_after
        threading.Thread(target=self.serve, daemon=True).start()

    def serve(self):
        os.write(self.master, b"\r\nWELCOME to the e-puck\r\n")
        buf = b""
        prox = [0, 0, 300, 0, 0, 300, 0, 0]  # walls on both sides, as in a corridor
        ambient = [3950] * 8
        while True:
            try:
                buf += os.read(self.master, 64)
            except OSError:
                return
            while len(buf) >= 8:  # the runner's cycle: BC ll lh rl rh B2 B1 00
                pkt, buf = buf[:8], buf[8:]
                assert pkt[0] == neg("D") and pkt[5:] == bytes([neg("N"), neg("O"), 0])
                self.speeds.append(struct.unpack("<hh", pkt[1:5]))
                if self.drop_after is not None and len(self.speeds) > self.drop_after:
                    continue  # the robot went silent
                os.write(self.master, struct.pack("<16h", *prox, *ambient))


def logged_run(tmp_path, duration: float) -> tuple[FakeRobot, Path, str]:
    """`hevo offboard` on a FakeRobot at 50 Hz for `duration` s with a log: the robot, the log, the output."""
    robot = FakeRobot()
    log = tmp_path / "run.jsonl"
    r = CliRunner().invoke(main, ["offboard", str(HYBRID), "--port", robot.path, "--duration", str(duration),
                                  "--period", "0.02", "--log", str(log)])  # fmt: skip
    assert r.exit_code == 0, r.output
    return robot, log, r.output


def test_offboard_runs_logs_and_stops_the_motors(tmp_path):
    robot, log, output = logged_run(tmp_path, 1.0)
    time.sleep(0.1)
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    assert 30 <= len(lines) <= 55
    first = lines[0]
    assert set(first) == {"cycle", "t", "prox", "ambient", "inputs", "active", "speeds", "link_ms", "overrun"}
    assert first["active"].startswith("rescue/") and len(first["inputs"]) == 17
    assert first["inputs"][1] > 0.4 and first["inputs"][2] > 0.4  # the lateral walls, through the inverted table
    assert any(s != (0, 0) for s in robot.speeds), "the tree drove the wheels"
    assert robot.speeds[-1] == (0, 0), "motors stopped on exit"
    assert "motors stopped" in output


def test_a_dropped_link_is_retried_then_ends_cleanly(tmp_path, monkeypatch):
    import hevo.robot.offboard as off

    monkeypatch.setattr(off, "BACKOFF_S", 0.01)
    robot = FakeRobot(drop_after=5)
    r = CliRunner().invoke(main, ["offboard", str(HYBRID), "--port", robot.path, "--duration", "30", "--period",
                                  "0.02"])  # fmt: skip
    assert r.exit_code == ExitCode.LINK_LOST, r.output
    assert "link lost" in r.output and "reconnections did not bring it back" in r.output
    assert "Traceback" not in r.output
    assert (0, 0) in robot.speeds[5:], "a stop was sent when the link failed"


def test_offboard_bad_input():
    r = CliRunner().invoke(main, ["offboard", str(HYBRID), "--port", "/dev/nonexistent"])
    assert r.exit_code == 2 and "cannot open /dev/nonexistent" in r.output
    r = CliRunner().invoke(main, ["offboard", str(HYBRID), "--port", "x", "--protocol", "morse"])
    assert r.exit_code == 2 and "--protocol morse" in r.output


def test_the_documented_log_line_has_the_logged_keys(tmp_path):
    import re

    doc = json.loads(re.search(r"```json\n(.*?)\n```", (ROOT / "docs" / "offboard.md").read_text(), re.S).group(1))
    _, log, _ = logged_run(tmp_path, 0.2)
    line = json.loads(log.read_text().splitlines()[0])
    assert set(doc) == set(line)
    assert line["prox"] == doc["prox"] and line["inputs"][:3] == doc["inputs"][:3]


def test_replay_checks_a_log_against_its_tree_and_plots_it(tmp_path):
    _, log, _ = logged_run(tmp_path, 0.6)
    png = tmp_path / "run.png"
    r = CliRunner().invoke(main, ["replay", str(log), str(HYBRID), "--plot", str(png), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    n = out["summary"]["cycles"]
    assert n >= 15 and out["replay"] == {"cycles": n, "matching": n, "first_mismatch": None}
    assert abs(sum(out["summary"]["active_share"].values()) - 1) < 1e-9
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the log of one tree does not replay as another's
    other = ROOT / "examples" / "tmaze-hybrid" / "tree.yaml"
    r = CliRunner().invoke(main, ["replay", str(log), str(other), "--json"])
    assert r.exit_code == 1 and json.loads(r.output.splitlines()[0])["replay"]["first_mismatch"]["cycle"] == 1
    # a speed changed by hand is found at its cycle
    rows = [json.loads(x) for x in log.read_text().splitlines()]
    rows[4]["speeds"][0] += 1
    log.write_text("".join(json.dumps(x) + "\n" for x in rows))
    r = CliRunner().invoke(main, ["replay", str(log), str(HYBRID), "--json"])
    rp = json.loads(r.output.splitlines()[0])["replay"]
    assert r.exit_code == 1 and rp["matching"] == n - 1 and rp["first_mismatch"]["cycle"] == 5
    assert rp["first_mismatch"]["logged"]["speeds"][0] == rp["first_mismatch"]["replayed"]["speeds"][0] + 1


def test_replay_bad_logs_name_the_line(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"cycle": 1}\n')
    r = CliRunner().invoke(main, ["replay", str(bad)])
    assert r.exit_code == 2 and f"{bad}:1: missing t, prox" in r.output and "Traceback" not in r.output
    bad.write_text("not json\n")
    r = CliRunner().invoke(main, ["replay", str(bad)])
    assert r.exit_code == 2 and f"{bad}:1: not JSON" in r.output
    r = CliRunner().invoke(main, ["replay", str(tmp_path / "none.jsonl")])
    assert r.exit_code == 2 and "cannot read the log" in r.output


def _spawn(robot: FakeRobot, *extra: str) -> subprocess.Popen:
    import sys

    cmd = [sys.executable, "-m", "hevo.cli", "offboard", str(HYBRID), "--port", robot.path, "--period", "0.05", *extra]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_a_signal_stops_the_motors_and_says_so(sig):
    """A real process on a real pseudo-terminal, killed while it drives: the last command it sends is a stop."""
    robot = FakeRobot()
    proc = _spawn(robot, "--duration", "60")
    deadline = time.monotonic() + 60
    while not any(s != (0, 0) for s in robot.speeds) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert any(s != (0, 0) for s in robot.speeds), "the tree never drove the wheels"
    proc.send_signal(sig)
    out, _ = proc.communicate(timeout=30)
    time.sleep(0.2)
    assert proc.returncode == 128 + sig, out
    assert robot.speeds[-1] == (0, 0), f"last command {robot.speeds[-1]}: motors left running"
    assert f"stopped by {signal.Signals(sig).name}: motors stopped" in out and "Traceback" not in out


def test_a_link_still_down_when_the_run_ends_is_not_a_clean_exit():
    robot = FakeRobot(drop_after=3)
    proc = _spawn(robot, "--duration", "1.5")
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == ExitCode.LINK_LOST, out
    assert "link lost" in out and "not back when the run ended" in out and "Traceback" not in out
    assert robot.speeds[-1] == (0, 0)


@pytest.mark.parametrize("opt,value", [("--period", "nan"), ("--period", "inf"), ("--period", "0"),
                                       ("--duration", "nan"), ("--duration", "inf"), ("--duration", "-1")])  # fmt: skip
def test_period_and_duration_are_validated(opt, value):
    r = CliRunner().invoke(main, ["offboard", str(HYBRID), "--port", "/dev/null", opt, value])
    assert r.exit_code == 2 and f"{opt} {value}" in r.output and "Traceback" not in r.output


def test_offboard_takes_the_configuration_export_writes(tmp_path):
    cfg = tmp_path / "offboard.json"
    cfg.write_text(json.dumps({"tree": str(HYBRID), "robot": "epuck1", "protocol": "epuck1-binary", "why": []}))
    robot = FakeRobot()
    r = CliRunner().invoke(main, ["offboard", str(cfg), "--port", robot.path, "--duration", "0.3", "--period", "0.05"])
    assert r.exit_code == 0, r.output
    assert any(s != (0, 0) for s in robot.speeds) and robot.speeds[-1] == (0, 0)
    cfg.write_text('{"robot": "epuck1"}')
    r = CliRunner().invoke(main, ["offboard", str(cfg), "--port", robot.path])
    assert r.exit_code == 2 and "expected a JSON object with the key tree" in r.output
