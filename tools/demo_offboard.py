"""The end of `make demo`: a trained tree driven off board against the virtual e-puck, one episode per
environment configuration, each ending when the virtual robot reports its episode's end.

    python tools/demo_offboard.py examples/tmaze-hybrid/tree.yaml [--configs 0 1 2 3] [--period 0.02]

The virtual e-puck (hevo virtual-epuck, pymunk) stands in for the robot on a pseudo-terminal, in the arena of
the tree's own task with the tree's rules; `hevo offboard` drives it over the e-puck1 binary protocol, ten times
faster than real time (`--period 0.02`: the virtual robot advances one control cycle per command).  Prints how
each episode ended and how many solved the task.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from hevo.tree import load_tree


def episode(tree: Path, task: str, rules: str, config: int, period: float, work: Path) -> dict:
    outcome = work / f"outcome-{config}.json"
    hevo = [sys.executable, "-m", "hevo.cli"]
    robot = subprocess.Popen([*hevo, "virtual-epuck", "--env", task, "--config", str(config), "--rules", rules,
                              "--outcome", str(outcome)], stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        port = robot.stdout.readline().strip()
        run = subprocess.run([*hevo, "offboard", str(tree), "--port", port, "--period", str(period), "--duration",
                              "300", "--until-outcome", str(outcome)], capture_output=True, text=True)  # fmt: skip
        if run.returncode != 0:
            raise SystemExit(f"hevo offboard failed ({run.returncode}):\n{run.stdout}{run.stderr}")
        for _ in range(50):
            if outcome.exists():
                break
            time.sleep(0.1)
        return json.loads(outcome.read_text()) if outcome.exists() else {"status": "running", "cycles": None}
    finally:
        robot.terminate()
        robot.wait(timeout=10)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("tree", type=Path)
    ap.add_argument("--configs", type=int, nargs="+", help="environment configurations (default: all)")
    ap.add_argument("--period", type=float, default=0.02, help="control period in seconds (default 0.02)")
    a = ap.parse_args()
    t = load_tree(a.tree)
    spec = t.nodes[t.root]
    task = spec.make_task()
    configs = a.configs if a.configs is not None else task.posteval_configs
    print(f"{t.name} off board against the virtual e-puck ({spec.task}, rules {task.opts.rules}):")
    solved = 0
    with tempfile.TemporaryDirectory(prefix="hevo-demo-") as work:
        for c in configs:
            out = episode(a.tree, spec.task, task.opts.rules, c, a.period, Path(work))
            solved += out["status"] == "solved"
            print(f"  configuration {c}: {out['status']} after {out['cycles']} control cycles")
    print(f"solved {solved} of {len(configs)} episodes off board")


if __name__ == "__main__":
    main()
