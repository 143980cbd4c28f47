"""GA, CMA-ES, NEAT and novelty search side by side (paper §3.1: the approach is compatible with NEAT and novelty
search for evolving the components): the same node, the same budget, `--runs` runs each, every run's best
genome scored on fresh post-evaluation samples, which no selection saw.

Subjects: Turn Left of examples/rescue-fig4 (a behaviour primitive on its ten turn mazes) and the hybrid
T-maze's Solve Maze of examples/tmaze-fig6 (a behaviour arbitrator over three preprogrammed behaviours).
Every algorithm gets the node's own network, task, samples and rules; the budget is generations x genomes x
samples, so at most generations x genomes x samples x steps control cycles (the cycles each one used are
reported).  The algorithms:

    ga        the paper's EA (elites 5)
    cmaes     CMA-ES over the same CTRNN genome, step size the node's init_sd
    neat      NEAT over networks of the node's inputs and outputs, up to 16 hidden neurons and 256 links
    novelty   the paper's EA selecting by novelty alone (final positions, k = 15); best genome by fitness

Writes docs/comparison.json and docs/img/comparison-*.png (the subjects not in --subjects keep theirs);
`python tools/reproduce.py` puts them in docs/reproduction.md.  Resumable: the run directories under --work keep
their checkpoints.

    python tools/compare_algorithms.py [--runs 10] [--generations 50] [--population 50] [--samples 20]
                                       [--posteval 50] [--work runs/compare] [--subjects turn-left,hybrid-tmaze]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hevo import plots  # noqa: E402
from hevo.evolve import evolve_run, load_run, prepare_output  # noqa: E402
from hevo.files import atomic_write_text, dumps  # noqa: E402
from hevo.pipeline import Resolver  # noqa: E402
from hevo.posteval import posteval_subject  # noqa: E402
from hevo.tree import load_tree  # noqa: E402

SUBJECTS = {
    "turn-left": ("examples/rescue-fig4/tree.yaml", "turn-left"),
    "hybrid-tmaze": ("examples/tmaze-fig6/tree.yaml", "solve-maze"),
}
ALGORITHMS = {
    "ga": {"evolution": {}},
    "cmaes": {"evolution": {"algorithm": "cmaes"}},
    "neat": {"evolution": {"algorithm": "neat", "neat": {"max_links": 256}}, "hidden": 16},
    "novelty": {"evolution": {"novelty": {"weight": 1.0}}},
}


def configured(spec, algorithm: str, args):
    """The node as this comparison evolves it: its own network and task, the comparison's budget."""
    over = ALGORITHMS[algorithm]
    budget = {"runs": args.runs, "generations": args.generations, "population": args.population,
              "samples": args.samples, "elites": 5}  # fmt: skip
    ev = spec.evolution.model_dump() | budget | over["evolution"]
    data = spec.model_dump() | {"evolution": ev, "posteval": {"samples": args.posteval}}
    data["hidden"] = over.get("hidden", spec.hidden)
    return type(spec).model_validate(data)


def run_subject(name: str, args) -> dict:
    tree_file, node = SUBJECTS[name]
    out: dict = {"tree": tree_file, "node": node, "algorithms": {}}
    for alg in args.algorithms:
        tree = load_tree(ROOT / tree_file)
        spec = configured(tree.nodes[node], alg, args)
        tree.nodes[node] = spec
        subject = Resolver(tree).subject(node)
        work = args.work / name / alg
        prepare_output(spec, work)
        t0 = time.perf_counter()
        for run in range(args.runs):
            evolve_run(subject, run, work)
        print(f"{name}/{alg}: evolved in {time.perf_counter() - t0:.0f} s", flush=True)
        pe = posteval_subject(subject, work)
        states = [load_run(work, r) for r in range(args.runs)]
        fresh = [r["fresh_solve_rate"] for r in pe["runs"]]
        out["algorithms"][alg] = {
            "fresh_solve_rate": fresh,
            "fresh_mean": float(np.mean(fresh)),
            "fresh_sd": float(np.std(fresh)),
            "fresh_best": float(np.max(fresh)),
            "history_best": [s.history["best"].tolist() for s in states],
            "control_cycles": float(sum(s.history["steps"].sum() for s in states)),
            "seconds": float(sum(s.history["seconds"].sum() for s in states)),
        }
        a = out["algorithms"][alg]
        print(f"{name}/{alg}: fresh solve rate {100 * a['fresh_mean']:.1f} % ± {100 * a['fresh_sd']:.1f} "
              f"(best run {100 * a['fresh_best']:.1f} %), {a['control_cycles']:.3g} cycles", flush=True)  # fmt: skip
    ex = configured(load_tree(ROOT / tree_file).nodes[node], "ga", args)
    out["budget"] = {"runs": args.runs, "generations": args.generations, "population": args.population,
                     "samples": args.samples, "steps": ex.max_steps, "posteval_per_config": args.posteval}  # fmt: skip
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--population", type=int, default=50)
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--posteval", type=int, default=50)
    ap.add_argument("--subjects", default=",".join(SUBJECTS))
    ap.add_argument("--algorithms", default=",".join(ALGORITHMS))
    ap.add_argument("--work", type=Path, default=ROOT / "runs" / "compare")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "comparison.json")
    ap.add_argument("--images", type=Path, default=ROOT / "docs" / "img")
    args = ap.parse_args()
    args.algorithms = [a for a in args.algorithms.split(",") if a]
    ran = {name: run_subject(name, args) for name in args.subjects.split(",") if name}
    # the subjects not run this time keep their results from the file (a changed task re-runs only its subject)
    result = json.loads(args.out.read_text()) if args.out.exists() else {}
    result = {name: ran.get(name, result.get(name)) for name in SUBJECTS if name in ran or name in result}
    args.images.mkdir(parents=True, exist_ok=True)
    for name, r in ran.items():
        algs = r["algorithms"]
        plots.fitness_trajectories({a: {"best": v["history_best"]} for a, v in algs.items()},
                                   args.images / f"comparison-{name}-fitness.png")  # fmt: skip
        plots.boxplot({a: np.array(v["fresh_solve_rate"]) * 100 for a, v in algs.items()},
                      args.images / f"comparison-{name}-solve-rates.png", "solve rate on fresh samples (%)",
                      f"{name}: every run's best genome")  # fmt: skip
    atomic_write_text(args.out, dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
