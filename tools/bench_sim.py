"""Benchmark of the batched simulator on the double T-maze workload (issue: core simulator).

Workload: 1 e-puck in the double T-maze, 4 IR x 7 rays + 2 light sensors, a 6-10-2 CTRNN, random genomes,
5000 episodes (100 genomes x 50 samples, at most 1000 steps).  Prints robot control steps per second with all
threads and with one, the same kernel run as plain Python (NUMBA_DISABLE_JIT=1, measured in this run on a
few episodes) as the reference path, and the wall time of one paper-scale generation (100 x 50 samples,
including sample construction, the GA and the checkpoint).

    python tools/bench_sim.py [--json] [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
NODE = ROOT / "examples" / "primitives" / "solve-maze.yaml"
JBOT_STEPS_PER_S_PER_CORE = 41_000  # docs/simulator.md, Speed, measured by others on this kind of machine
JBOT_GENERATION_S = 32.0


def workload(n_genomes: int, n_samples: int, seed: int = 0):
    from hevo.config import load_node
    from hevo.evaluate import Subject, generation_samples

    node = load_node(NODE)
    node = node.model_copy(update={"evolution": node.evolution.model_copy(update={"samples": n_samples})})
    subject = Subject.primitive(node)
    batch = generation_samples(subject, run=0, generation=seed)
    genomes = 2.0 * np.random.default_rng(seed).standard_normal((n_genomes, 202))
    return subject, genomes, batch


def steps_per_s(n_genomes: int, n_samples: int, repeat: int) -> tuple[float, int]:
    from hevo.evaluate import evaluate

    subject, genomes, batch = workload(n_genomes, n_samples)
    evaluate(subject, genomes[:2], batch)  # load or compile the kernel
    best, steps = 0.0, 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        ev = evaluate(subject, genomes, batch)
        dt = time.perf_counter() - t0
        steps = ev.steps
        best = max(best, steps / dt)
    return best, steps


def python_reference(n_genomes: int, n_samples: int) -> float:
    """The same kernel code, interpreted (NUMBA_DISABLE_JIT=1), in a subprocess."""
    code = (
        "import sys, time; sys.path.insert(0, sys.argv[1]); from tools.bench_sim import workload; "
        "from hevo.evaluate import evaluate; s, g, b = workload(int(sys.argv[2]), int(sys.argv[3])); "
        "t0 = time.perf_counter(); ev = evaluate(s, g, b); print(ev.steps / (time.perf_counter() - t0))"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    res = subprocess.run(
        [sys.executable, "-c", code, str(ROOT), str(n_genomes), str(n_samples)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return float(res.stdout.strip().splitlines()[-1])


def generation_seconds() -> float:
    from hevo.config import load_node
    from hevo.evaluate import Subject
    from hevo.evolve import evolve_run, prepare_output

    node = load_node(NODE)
    node = node.model_copy(update={"evolution": node.evolution.model_copy(update={"generations": 1})})
    with tempfile.TemporaryDirectory() as d:
        prepare_output(node, Path(d))
        t0 = time.perf_counter()
        evolve_run(Subject.primitive(node), 0, Path(d))
        return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    threads = numba.get_num_threads()
    rate, steps = steps_per_s(100, 50, args.repeat)
    numba.set_num_threads(1)
    rate_1, _ = steps_per_s(100, 50, args.repeat)
    numba.set_num_threads(threads)
    py_rate = python_reference(4, 5)
    gen_s = generation_seconds()
    result = {
        "workload": "double T-maze, 1 e-puck, 4 IR x 7 rays + 2 light, 6-10-2 CTRNN, random genomes, "
        "5000 episodes (100 genomes x 50 samples), <= 1000 steps",
        "threads": threads,
        "episodes": 5000,
        "robot_steps": steps,
        "robot_steps_per_s": round(rate),
        "robot_steps_per_s_1_thread": round(rate_1),
        "python_reference_steps_per_s": round(py_rate),
        "speedup_vs_python_reference": round(rate / py_rate, 1),
        "paper_generation_seconds": round(gen_s, 3),
        "jbotevolver_quoted": {"steps_per_s_per_core": JBOT_STEPS_PER_S_PER_CORE, "generation_s": JBOT_GENERATION_S},
    }
    if args.json:
        print(json.dumps(result))
        return
    print(result["workload"])
    print(f"  {rate / 1e6:6.2f} M robot steps/s with {threads} threads ({steps} steps)")
    print(f"  {rate_1 / 1e6:6.2f} M robot steps/s with 1 thread")
    print(f"  {py_rate / 1e3:6.2f} k robot steps/s, same kernel interpreted (reference path)")
    print(f"  ratio vs reference: {rate / py_rate:.0f}x")
    print(f"  paper-scale generation (100 x 50 samples): {gen_s:.2f} s")
    print(
        f"  for comparison, quoted JBotEvolver figures (docs/simulator.md, Speed, not measured here): "
        f"{JBOT_STEPS_PER_S_PER_CORE / 1e3:.0f} k steps/s per core "
        f"({rate_1 / JBOT_STEPS_PER_S_PER_CORE:.0f}x per core), "
        f"{JBOT_GENERATION_S:.0f} s per generation"
    )


if __name__ == "__main__":
    main()
