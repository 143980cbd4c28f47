"""Benchmark of the batched simulator on the double T-maze workload, optionally side by side with another revision.

Workload (`--workload tmaze`, the default): 1 e-puck in the double T-maze, 4 IR x 7 rays + 2 light sensors, a
6-10-2 CTRNN, random genomes, 5000 episodes (100 genomes x 50 samples, at most 1000 steps), the task's default
rules.  `--workload clean`: Fig. 8's Clean primitive (examples/cleaning-fig8: one room, falling dust, 4 IR + 8
dust sensors, a 12-5-3 CTRNN), 1000 episodes (20 genomes x 50 samples, at most 3000 steps).  Prints robot
control steps per second on 1 thread and on all threads, and the wall time of one paper-scale generation (100
genomes x the node's samples, including sample construction, the GA and the checkpoint).

With `--baseline REV` the same measurements run on a git worktree of REV (its hevo package, this script's
workload), alternating with this checkout's, and the ratios are printed: a speed-up is read side by side on
one machine in one invocation, never against figures from another.  Without it, the kernel interpreted
(NUMBA_DISABLE_JIT=1, a few episodes) is the reference path.

With `--jbot DIR` (tools/jbotevolver/build.sh's output; the tmaze workload) JBotEvolver d9539d0 runs the same
workload's first genomes on one thread in the same invocation (tools/jbotevolver/Bench.java: a simulator per
sample, as its evolution builds them, after a warm-up pass), and the per-core ratio is printed measured, not
quoted.  Its build has the wheel, light and room sensors' noise compiled out (less work than hevo's side does).

    python tools/bench_sim.py [--workload tmaze|clean] [--json] [--repeat N] [--rounds N] [--baseline REV]
                              [--jbot DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# workload -> (node file, or tree file and node), genomes and samples of a measurement, genomes and samples of
# the interpreted reference, its description
WORKLOADS = {
    "tmaze": (
        (ROOT / "examples" / "primitives" / "solve-maze.yaml", None),
        100,
        50,
        (4, 5),
        "double T-maze, 1 e-puck, 4 IR x 7 rays + 2 light, 6-10-2 CTRNN, random genomes, 5000 episodes "
        "(100 genomes x 50 samples), <= 1000 steps",
    ),
    "clean": (
        (ROOT / "examples" / "cleaning-fig8" / "tree.yaml", "clean"),
        20,
        50,
        (2, 2),
        "Fig. 8's Clean, 1 e-puck, 4 IR x 7 rays + 8 dust, 12-5-3 CTRNN, random genomes, 1000 episodes "
        "(20 genomes x 50 samples), <= 3000 steps",
    ),
}
JBOT_STEPS_PER_S_PER_CORE = 20_000  # docs/simulator.md, Speed: Java 17, sequential executor, paper scale


def node_config(name: str):
    """The workload's node, from its node file or its tree."""
    from hevo.config import load_node
    from hevo.tree import load_tree

    path, node = WORKLOADS[name][0]
    return load_node(path) if node is None else load_tree(path).nodes[node]


def workload(name: str, n_genomes: int, n_samples: int, seed: int = 0):
    import numpy as np

    from hevo.evaluate import Subject, generation_samples

    node = node_config(name)
    node = node.model_copy(update={"evolution": node.evolution.model_copy(update={"samples": n_samples})})
    subject = Subject.primitive(node)
    batch = generation_samples(subject, run=0, generation=seed)
    genomes = 2.0 * np.random.default_rng(seed).standard_normal((n_genomes, subject.genome_length))
    return subject, genomes, batch


def steps_per_s(name: str, threads: int, repeat: int) -> tuple[float, int]:
    """Best of `repeat` evaluations of the workload on `threads` threads."""
    import numba

    from hevo.evaluate import evaluate

    numba.set_num_threads(threads)
    subject, genomes, batch = workload(name, *WORKLOADS[name][1:3])
    evaluate(subject, genomes[:2], batch)  # load or compile the kernel
    best, steps = 0.0, 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        ev = evaluate(subject, genomes, batch)
        dt = time.perf_counter() - t0
        steps = ev.steps
        best = max(best, steps / dt)
    return best, steps


def generation_seconds(name: str, threads: int) -> float:
    import numba

    from hevo.evaluate import Subject
    from hevo.evolve import evolve_run, prepare_output

    numba.set_num_threads(threads)
    node = node_config(name)
    node = node.model_copy(update={"evolution": node.evolution.model_copy(update={"generations": 1})})
    with tempfile.TemporaryDirectory() as d:
        prepare_output(node, Path(d))
        t0 = time.perf_counter()
        evolve_run(Subject.primitive(node), 0, Path(d))
        return time.perf_counter() - t0


def measure(name: str, repeat: int) -> dict:
    """Every figure of one side, in this process (the hevo on sys.path)."""
    import numba

    threads = numba.config.NUMBA_NUM_THREADS
    rate_1, steps = steps_per_s(name, 1, repeat)
    rate_n, _ = steps_per_s(name, threads, repeat)
    return {
        "threads": threads,
        "robot_steps": steps,
        "robot_steps_per_s_1_thread": rate_1,
        "robot_steps_per_s": rate_n,
        "paper_generation_seconds": generation_seconds(name, threads),
    }


def json_in(src: Path, script: str, *args: str) -> dict:
    """The JSON object `script` prints last, run in a fresh interpreter importing hevo from `src`."""
    out = subprocess.run(
        [sys.executable, script, *args],
        env=dict(os.environ, PYTHONPATH=str(src)),
        cwd=src,
        capture_output=True,
        text=True,
    )
    if out.returncode != 0:
        sys.exit(f"{Path(script).stem}: measuring {src} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_side(src: Path, name: str, repeat: int) -> dict:
    """`measure` in a fresh interpreter importing hevo from `src`."""
    return json_in(src, str(Path(__file__).resolve()), "--measure", "--workload", name, "--repeat", str(repeat))


def best_of(a: dict | None, b: dict) -> dict:
    if a is None:
        return b
    return {
        **b,
        "robot_steps_per_s_1_thread": max(a["robot_steps_per_s_1_thread"], b["robot_steps_per_s_1_thread"]),
        "robot_steps_per_s": max(a["robot_steps_per_s"], b["robot_steps_per_s"]),
        "paper_generation_seconds": min(a["paper_generation_seconds"], b["paper_generation_seconds"]),
    }


def python_reference(name: str, n_genomes: int, n_samples: int) -> float:
    """The same kernel code, interpreted (NUMBA_DISABLE_JIT=1), in a subprocess."""
    code = (
        "import sys, time; sys.path.insert(0, sys.argv[1]); from tools.bench_sim import workload; "
        "from hevo.evaluate import evaluate; s, g, b = workload(sys.argv[2], int(sys.argv[3]), int(sys.argv[4])); "
        "t0 = time.perf_counter(); ev = evaluate(s, g, b); print(ev.steps / (time.perf_counter() - t0))"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    res = subprocess.run(
        [sys.executable, "-c", code, str(ROOT), name, str(n_genomes), str(n_samples)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return float(res.stdout.strip().splitlines()[-1])


@contextmanager
def baseline_checkout(rev: str) -> Iterator[Path]:
    """A git worktree of `rev` in a temporary directory, removed afterwards."""
    with tempfile.TemporaryDirectory(prefix="hevo-bench-") as tmp:
        path = worktree(rev, Path(tmp))
        try:
            yield path
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(path)], check=False)


def worktree(rev: str, where: Path) -> Path:
    path = where / "baseline"
    res = subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", "--force", str(path), rev],
        capture_output=True,
        text=True,
    )
    if res.returncode != 0:
        sys.exit(f"bench_sim: cannot check out {rev!r}: {res.stderr.strip()}")
    for sub in ("codegen", "templates"):  # the checkout's package-dir mapping, without installing the worktree
        if (path / sub).is_dir() and not (path / "hevo" / sub).exists():
            (path / "hevo" / sub).symlink_to(Path("..") / sub)
    return path


def jbot_steps_per_s(jbot: Path, genomes: int = 20, samples: int = 20) -> tuple[float, int]:
    """JBotEvolver's robot steps per second on the tmaze workload's first `genomes` genomes x `samples` samples
    (the double T-maze's four light configurations in turn, at most 1000 steps), one thread."""
    import numpy as np

    sys.path.insert(0, str(ROOT / "tools"))
    import jbot_compare as J

    _, g, _ = workload("tmaze", genomes, 1)
    stem, n, paths, mirror, _ = J.CASES["solve-maze"]
    conf_text = J.CONF.format(hidden=10, steps=1000, maze=stem, n=n, paths=paths, mirror=mirror,
                              light_sensor=J.LIGHT_SENSOR, light_input=J.LIGHT_INPUT)  # fmt: skip
    with tempfile.TemporaryDirectory() as d:
        conf, gfile = Path(d) / "bench.conf", Path(d) / "genomes.txt"
        conf.write_text(conf_text)
        gfile.write_text("\n".join(",".join(repr(float(v)) for v in row) for row in np.asarray(g)))
        cp = (jbot / "classpath.txt").read_text().strip()
        out = subprocess.run(["java", "-cp", cp, "Bench", str(conf), str(gfile), str(samples)], cwd=jbot,
                             capture_output=True, text=True, check=True).stdout.split()  # fmt: skip
    steps, seconds = int(out[out.index("steps") + 1]), float(out[out.index("seconds") + 1])
    return steps / seconds, steps


def jbot_line(jbot: Path | None, rate_1: float) -> str:
    if jbot is None:
        return (f"JBotEvolver, quoted (docs/simulator.md, not measured here): {JBOT_STEPS_PER_S_PER_CORE / 1e3:.0f} k "
                f"steps/s per core ({rate_1 / JBOT_STEPS_PER_S_PER_CORE:.0f}x per core)")  # fmt: skip
    rate, steps = jbot_steps_per_s(jbot)
    return (f"JBotEvolver d9539d0, measured now on one thread ({steps} steps): {rate / 1e3:.1f} k steps/s; hevo "
            f"{rate_1 / rate:.0f}x per core")  # fmt: skip


def compare(rev: str, name: str, repeat: int, rounds: int, as_json: bool, jbot: Path | None = None) -> None:
    with baseline_checkout(rev) as base_src:
        base = cur = None
        for _ in range(rounds):  # alternate, so drift in the machine's load hits both sides alike
            base = best_of(base, run_side(base_src, name, repeat))
            cur = best_of(cur, run_side(ROOT, name, repeat))
    ratio = {
        "robot_steps_per_s_1_thread": cur["robot_steps_per_s_1_thread"] / base["robot_steps_per_s_1_thread"],
        "robot_steps_per_s": cur["robot_steps_per_s"] / base["robot_steps_per_s"],
        "paper_generation": base["paper_generation_seconds"] / cur["paper_generation_seconds"],
    }
    if as_json:
        out = {"workload": name, "baseline": rev, "baseline_figures": base, "figures": cur, "speedup": ratio}
        print(json.dumps(out))
        return
    n = cur["threads"]
    print(f"{WORKLOADS[name][4]}; this checkout against {rev}, best of {rounds} x {repeat}")
    print(f"{'':34}{'baseline':>12}{'this':>12}{'ratio':>8}")
    rows = [
        ("robot steps/s, 1 thread", "robot_steps_per_s_1_thread", 1e-6, "M", False),
        (f"robot steps/s, {n} threads", "robot_steps_per_s", 1e-6, "M", False),
        ("paper-scale generation", "paper_generation_seconds", 1.0, "s", True),
    ]
    for label, key, scale, unit, inverse in rows:
        b, c = base[key] * scale, cur[key] * scale
        r = b / c if inverse else c / b
        print(f"{label:34}{b:10.3f} {unit}{c:10.3f} {unit}{r:7.2f}x")
    print(f"steps per workload: baseline {base['robot_steps']}, this {cur['robot_steps']}")
    print(jbot_line(jbot, cur["robot_steps_per_s_1_thread"]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workload", choices=sorted(WORKLOADS), default="tmaze", help="what is simulated")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeat", type=int, default=3, help="evaluations per measurement; the best counts")
    ap.add_argument("--rounds", type=int, default=2, help="with --baseline: alternating rounds per side")
    ap.add_argument("--baseline", metavar="REV", help="a git revision measured side by side with this checkout")
    ap.add_argument("--jbot", type=Path, metavar="DIR", help="tools/jbotevolver/build.sh's output: measure it too")
    ap.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)  # one side, as JSON
    args = ap.parse_args()
    if args.repeat < 1 or args.rounds < 1:
        ap.error("--repeat and --rounds must be at least 1")
    if args.jbot and args.workload != "tmaze":
        ap.error("--jbot runs the tmaze workload only")
    if args.jbot and not (args.jbot / "classpath.txt").exists():
        ap.error(f"--jbot {args.jbot}: no classpath.txt there; build it with tools/jbotevolver/build.sh")
    if args.measure:
        print(json.dumps(measure(args.workload, args.repeat)))
        return
    if args.baseline:
        compare(args.baseline, args.workload, args.repeat, args.rounds, args.json, args.jbot)
        return
    cur = measure(args.workload, args.repeat)
    py_rate = python_reference(args.workload, *WORKLOADS[args.workload][3])
    rate, rate_1 = cur["robot_steps_per_s"], cur["robot_steps_per_s_1_thread"]
    result = {
        "workload": WORKLOADS[args.workload][4],
        **{k: round(v) if isinstance(v, float) and k != "paper_generation_seconds" else v for k, v in cur.items()},
        "paper_generation_seconds": round(cur["paper_generation_seconds"], 3),
        "python_reference_steps_per_s": round(py_rate),
        "speedup_vs_python_reference": round(rate / py_rate, 1),
    }
    if args.json:
        print(json.dumps(result))
        return
    print(result["workload"])
    print(f"  {rate / 1e6:6.2f} M robot steps/s with {cur['threads']} threads ({cur['robot_steps']} steps)")
    print(f"  {rate_1 / 1e6:6.2f} M robot steps/s with 1 thread")
    print(f"  {py_rate / 1e3:6.2f} k robot steps/s, same kernel interpreted (reference path)")
    print(f"  ratio vs reference: {rate / py_rate:.0f}x")
    print(f"  paper-scale generation (100 genomes x the node's samples): {cur['paper_generation_seconds']:.2f} s")
    print("  " + jbot_line(args.jbot, rate_1))


if __name__ == "__main__":
    main()
