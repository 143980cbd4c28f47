"""A trained node's solve rate on its own task beside another task: where its parent hands it the robot.

A sub-controller is evolved (and post-evaluated) from its own task's starts; in the whole task its parent
chooses it wherever the robot then is.  Running the selected controller, unchanged, on a task that starts
where the parent hands over (e.g. `rescue-maze` for Solve Maze) measures what that costs it.  Each extra
`--options` JSON object is one more row, on the other task with those options.

    python tools/handed.py [TREE] [--node solve-maze] [--task rescue-maze] [--options '{"heading_jitter_deg": 0}']
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from hevo.controller.program import compile_program
from hevo.evaluate import Subject, evaluate, posteval_samples
from hevo.pipeline import Resolver, read_result
from hevo.tasks import TASKS
from hevo.tree import load_tree


def solve_rate(res: Resolver, node: str, task: str, options: dict, per_config: int) -> float:
    spec = res.tree.nodes[node].model_copy(update={"task": task, "task_options": options})
    subject = Subject(spec, spec.make_task(), compile_program(res.node(node, evolving=True)))
    genome = np.asarray(read_result(res.tree, node)["genome"], dtype=np.float64)
    return float(evaluate(subject, genome[None], posteval_samples(subject, per_config)).solved.mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tree", nargs="?", default=Path("examples/rescue/tree.yaml"), type=Path)
    ap.add_argument("--node", default="solve-maze")
    ap.add_argument("--task", default="rescue-maze", choices=sorted(TASKS), help="where the parent hands over")
    ap.add_argument("--options", action="append", default=[], type=json.loads, help="task options (JSON)")
    ap.add_argument("--samples", type=int, help="per configuration (default: the node's post-evaluation's)")
    args = ap.parse_args()
    res = Resolver(load_tree(args.tree))
    if args.node not in res.tree.nodes or read_result(res.tree, args.node) is None:
        ap.error(f"--node {args.node}: not an evolved node with a result in {args.tree}")
    spec = res.tree.nodes[args.node]
    n = args.samples or spec.posteval.samples
    print(f"{args.tree}: {args.node}'s selected controller, {n} samples per configuration")
    # the other task runs under the rules the node was evolved with (collisions, the sensor model)
    own = spec.make_task().opts
    carried = {"end_on_collision": own.end_on_collision, "rules": own.rules}
    rows = [(spec.task, spec.task_options, ""), *((args.task, {**carried, **o}, json.dumps(o) if o else "")
                                                   for o in [{}, *args.options])]  # fmt: skip
    for task, opts, extra in rows:
        print(f"  {solve_rate(res, args.node, task, opts, n):7.1%}  {task} {extra}".rstrip())


if __name__ == "__main__":
    main()
