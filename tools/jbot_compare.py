"""hevo beside JBotEvolver d9539d0, the code the paper ran: the same genome in the same maze sample, step by step.

    tools/jbotevolver/build.sh CHECKOUT /tmp/jbot            # once: JBotEvolver with the wheel noise compiled out
    python tools/jbot_compare.py --jbot /tmp/jbot            # the comparison table
    python tools/jbot_compare.py --jbot /tmp/jbot --write    # and JBotEvolver's side to tests/data (the test's)

Both sides run without noise (JBotEvolver's `noiseenabled=0`, `offsetnoise=0`, its wheel noise compiled out;
hevo's `ir_noise` and `wheel_noise` off) and without randomised starts or cell sizes, hevo's IR sensors reading
the reference rows JBotEvolver's drew.  The genomes are the evolved primitives of examples/rescue-fig4, each in
every maze of its task (docs/simulator.md, "Checked side by side with JBotEvolver").
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "jbotevolver-d9539d0.npz"
INPUTS = ["ir_front_right", "ir_right", "ir_left", "ir_front_left"]
# JBotEvolver's configuration of the paper's primitives (conf_examples/left_primitive.conf at eb1d9fc), noise off
CONF = """\
--robots classname=simulation.robot.Epuck,numberofrobots=1,orientation=90,radius=0.0375,distancewheels=0.053,\
sensors=(EpuckIRSensor=(classname=simulation.robot.sensors.EpuckIRSensor,id=1,angle=70,numberofsensors=4,\
offsetnoise=0,fixedsensor=1,numberofrays=7,randomizedreferences=0,cutoffangle=45,noiseenabled=0)),\
actuators=(TwoWheelActuator=(classname=simulation.robot.actuators.TwoWheelActuator,id=1,maxspeed=0.1))
--controllers classname=evolutionaryrobotics.neuralnetworks.NeuralNetworkController,\
network=(classname=evolutionaryrobotics.neuralnetworks.CTRNNMultilayer,hiddennodes={hidden},\
inputs=(EpuckIRNNInput=(classname=evolutionaryrobotics.neuralnetworks.inputs.EpuckIRNNInput,id=1)),\
outputs=(TwoWheelNNOutput=(classname=evolutionaryrobotics.neuralnetworks.outputs.TwoWheelNNOutput,id=1)))
--evaluation classname=evolutionaryrobotics.evaluationfunctions.TMazeEvaluationFunction,maxsteps={steps},\
dieonforbidden=1
--environment classname=simulation.environment.TMazeEnvironment,mazename={maze},numberofmazes={n},\
numberofdifferentsamples=1,teleport=1,forbiddenarea=4,steps={steps},mirror={mirror},randomizeorientation=0,\
randomizex=0,randomizey=0,widthchange=0
--population classname=evolutionaryrobotics.populations.MuLambdaPopulation
"""
# task, JBotEvolver's maze file stem and count, mirrored
CASES = {"turn-left": ("leftturn", 10, 0), "turn-right": ("leftturn", 10, 1), "follow-wall": ("corridor", 4, 0)}


class Midpoints:
    """A generator that draws the middle of every range: a task's sample with no randomisation at all."""

    def uniform(self, low=0.0, high=1.0, size=None):
        return (low + high) / 2 if size is None else np.full(size, (low + high) / 2)

    def integers(self, low, high=None, size=None):
        return 0 if size is None else np.zeros(size, dtype=np.int64)

    def choice(self, a, size=None):
        return a[0] if size is None else np.full(size, a[0])


def hevo_episode(task: str, maze: int, genome: np.ndarray, rows, hidden: int, steps: int) -> dict:
    """hevo's run of JBotEvolver's sample `maze` (path 0 of the task's maze `maze`): poses (T, 3) after each
    step, IR readings (T, 4), steps, status and fitness."""
    from hevo.config import NodeConfig
    from hevo.evaluate import Subject
    from hevo.sim.kernel import simulate
    from hevo.sim.world import SampleBuilder

    node = NodeConfig.model_validate({"name": "side", "task": task, "inputs": INPUTS, "hidden": hidden,
                                      "steps": steps, "evolution": {"samples": 1}})  # fmt: skip
    sub = Subject.primitive(node)
    cfg = [k for k, c in enumerate(sub.task.configs) if c.path == 0][maze]
    b = SampleBuilder()
    sub.task._add(b, Midpoints(), cfg, 4)
    batch = b.build()
    batch.ir_rows[0], batch.ir_offsets[0] = rows, 0.0
    params = replace(sub.task.sim_params(), ir_noise=False, wheel_noise=0.0)
    out, rec = simulate(np.asarray(genome)[None], batch, program=sub.program, steps=steps, params=params, record=1)
    n = int(out.steps[0])
    return {"poses": rec.poses[0, :n], "ir": rec.sensors[0, :n, :4], "steps": n, "status": int(out.status[0]),
            "fitness": float(sub.task.fitness(out, batch, steps)[0])}  # fmt: skip


def jbot_episode(jbot: Path, task: str, maze: int, genome: np.ndarray, hidden: int, steps: int) -> dict:
    stem, n, mirror = CASES[task]
    with tempfile.TemporaryDirectory() as d:
        conf, gfile = Path(d) / "side.conf", Path(d) / "genome.txt"
        conf.write_text(CONF.format(hidden=hidden, steps=steps, maze=stem, n=n, mirror=mirror))
        gfile.write_text(",".join(repr(float(v)) for v in genome))
        cp = (jbot / "classpath.txt").read_text().strip()
        res = subprocess.run(["java", "-cp", cp, "SideBySide", str(conf), str(maze), str(gfile)], cwd=jbot,
                             capture_output=True, text=True, timeout=120, check=True)  # fmt: skip
    lines = res.stdout.splitlines()
    rows = [int(v) for v in lines[0].split()[1:]]
    table = np.array([[float(v) for v in ln.split()] for ln in lines[2:] if ln[:1].isdigit()])
    return {"rows": np.array(rows), "poses": table[:, 1:4], "ir": table[:, 4:8], "steps": len(table),
            "fitness": float(table[-1, -1])}  # fmt: skip


def compare(h: dict, j: dict) -> dict:
    m = min(h["steps"], j["steps"])
    dth = np.angle(np.exp(1j * (h["poses"][:m, 2] - j["poses"][:m, 2])))
    return {"steps": (h["steps"], j["steps"]), "fitness": (h["fitness"], j["fitness"]),
            "pos": float(np.abs(h["poses"][:m, :2] - j["poses"][:m, :2]).max()), "heading": float(np.abs(dth).max()),
            "ir": float(np.abs(h["ir"][:m] - j["ir"][:m]).max())}  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jbot", type=Path, required=True, help="the directory tools/jbotevolver/build.sh built")
    ap.add_argument("--write", action="store_true", help=f"save JBotEvolver's side to {DATA.relative_to(ROOT)}")
    args = ap.parse_args()
    saved: dict[str, np.ndarray] = {}
    exact = total = 0
    for task, (_, n, _) in CASES.items():
        trained = json.loads((ROOT / "examples" / "rescue-fig4" / "trained" / f"{task}.json").read_text())
        genome, hidden, steps = np.array(trained["genome"]), int(trained["layout"][1]), 300
        for maze in range(n):
            j = jbot_episode(args.jbot, task, maze, genome, hidden, steps)
            h = hevo_episode(task, maze, genome, j["rows"], hidden, steps)
            c = compare(h, j)
            total += 1
            exact += c["pos"] < 2e-6
            print(f"{task:11s} maze {maze}: steps {c['steps'][0]:3d} / {c['steps'][1]:3d}, fitness "
                  f"{c['fitness'][0]:.4f} / {c['fitness'][1]:.4f}, max |d position| {c['pos']:.1e} m, "
                  f"|d heading| {c['heading']:.1e}, |d IR| {c['ir']:.1e}  (hevo / JBotEvolver)")  # fmt: skip
            key = f"{task}/{maze}"
            saved.update({f"{key}/genome": genome, f"{key}/rows": j["rows"], f"{key}/poses": j["poses"],
                          f"{key}/ir": j["ir"], f"{key}/fitness": np.float64(j["fitness"]),
                          f"{key}/hidden": np.int64(hidden), f"{key}/steps": np.int64(steps)})  # fmt: skip
    print(f"{exact} of {total} episodes agree to the printed 1e-6 m at every step")
    if args.write:
        np.savez_compressed(DATA, **saved)
        print(f"wrote {DATA.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
