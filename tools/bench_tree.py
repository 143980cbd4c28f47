"""Benchmark: hierarchical controllers in the compiled kernel against a plain CTRNN (issue: hierarchy).

The same samples of the double T-maze (100 genomes x 50 samples, 500 cycles each, episodes not ended by
collisions so every controller does the same number of steps) run with

    plain      a 6-10-2 CTRNN (the monolithic T-maze network)
    hybrid     the hybrid T-maze of Fig. 6: a 6-10-3 arbitrator over three preprogrammed primitives
    rescue     the shape of Fig. 4: a 7-10-3 arbitrator over a 4-10-2 primitive and two 6-10-3 / 4-10-3
               arbitrators over three 4-10-2 primitives each (random genomes everywhere)

and prints robot steps per second and each hierarchy's throughput as a ratio of the plain one, measured in
this run.  Targets: the hierarchy issue's, hybrid within 2x of plain (ratio >= 0.5); the speed issue's,
hybrid and rescue shape both >= 0.9x of plain.

`--parts` also prints where a plain step's time goes, by knocking parts out of the same run: a controller
that costs nothing (a fixed forward reflex), then the IR noise off, then the IR range cut to 0.1 mm (no ray
reaches a wall); the differences are the controller, the IR noise draws and the ray casts with their table
lookups.

`--baseline REV` measures a git worktree of REV (its hevo package, this script's workload) alternating with
this checkout, `--rounds` times each, and prints every controller's steps per second on both sides and their
ratio: a change to the program walk is read side by side in one invocation (tools/bench_sim.py does the same
for the simulator).

    python tools/bench_tree.py [--json] [--repeat N] [--parts] [--baseline REV [--rounds N]]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np
from bench_sim import baseline_checkout, json_in

from hevo.controller.ctrnn import Layout
from hevo.controller.preprogrammed import FollowWall, Turn
from hevo.controller.program import (
    KIND_ARBITRATOR,
    KIND_PREPROGRAMMED,
    KIND_PRIMITIVE,
    PP_LINEAR,
    Node,
    Program,
    compile_program,
)
from hevo.evaluate import keyed
from hevo.sim.kernel import SimParams, ctrnn_program, simulate
from hevo.tasks import SolveMaze

GENOMES, SAMPLES, STEPS = 100, 50, 500
IR = [0, 1, 2, 3]
IR_LIGHT = [0, 1, 2, 3, 4, 5]


def _random_node(rng, name, kind, inputs, children=()):
    n = Node(name, kind, inputs, 10, children=list(children))
    n.params = rng.normal(0, 2, Layout(len(inputs), 10, n.n_outputs).genome_length)
    return n


def programs(rng: np.random.Generator) -> dict[str, Program]:
    def pp():
        turns = [Turn(behaviour="turn-left").node("tl"), Turn(behaviour="turn-right").node("tr")]
        return [FollowWall().node("fw"), *turns]

    def prims():
        return [_random_node(rng, f"p{i}", KIND_PRIMITIVE, IR) for i in range(3)]

    rescue = Node(
        "rescue",
        KIND_ARBITRATOR,
        IR_LIGHT + [6],
        10,
        children=[
            _random_node(rng, "exit", KIND_PRIMITIVE, IR),
            _random_node(rng, "maze", KIND_ARBITRATOR, IR_LIGHT, prims()),
            _random_node(rng, "back", KIND_ARBITRATOR, IR, prims()),
        ],
    )
    return {
        "plain": ctrnn_program(IR_LIGHT, 10),
        "hybrid": compile_program(Node("arb", KIND_ARBITRATOR, IR_LIGHT, 10, children=pp())),
        "rescue": compile_program(rescue),
    }


def rate(prog: Program, genomes: np.ndarray, batch, params: SimParams, repeat: int) -> float:
    simulate(genomes[:2], batch, program=prog, steps=STEPS, params=params)  # load or compile
    best = 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        out, _ = simulate(genomes, batch, program=prog, steps=STEPS, params=params)
        best = max(best, out.steps.sum() / (time.perf_counter() - t0))
    return best


def compare(rev: str, repeat: int, rounds: int, as_json: bool) -> None:
    root = Path(__file__).resolve().parents[1]
    base: dict[str, int] = {}
    cur: dict[str, int] = {}
    with baseline_checkout(rev) as base_src:
        for _ in range(rounds):  # alternate, so drift in the machine's load hits both sides alike
            for side, src in ((base, base_src), (cur, root)):
                figures = json_in(src, str(Path(__file__).resolve()), "--json", "--repeat", str(repeat))
                for k, v in figures["steps_per_s"].items():
                    side[k] = max(side.get(k, 0), v)
    ratio = {k: round(cur[k] / base[k], 3) for k in cur if k in base}
    if as_json:
        print(json.dumps({"baseline": rev, "baseline_steps_per_s": base, "steps_per_s": cur, "speedup": ratio}))
        return
    print(f"double T-maze, {GENOMES} genomes x {SAMPLES} samples x {STEPS} cycles; this checkout against {rev}, "
          f"best of {rounds} x {repeat}")  # fmt: skip
    print(f"{'':9}{'baseline':>12}{'this':>12}{'ratio':>8}{'x plain, baseline':>20}{'this':>7}")
    for k in cur:
        if k in base:
            print(
                f"  {k:7s}{base[k] / 1e6:10.2f} M{cur[k] / 1e6:10.2f} M{ratio[k]:7.2f}x"
                f"{base[k] / base['plain']:19.2f}x{cur[k] / cur['plain']:6.2f}x"
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--parts", action="store_true", help="also where a plain step's time goes (knock-outs)")
    ap.add_argument("--baseline", metavar="REV", help="a git revision measured side by side with this checkout")
    ap.add_argument("--rounds", type=int, default=2, help="with --baseline: alternating rounds per side")
    args = ap.parse_args()
    if args.repeat < 1 or args.rounds < 1:
        ap.error("--repeat and --rounds must be at least 1")
    if args.baseline:
        compare(args.baseline, args.repeat, args.rounds, args.json)
        return
    rng = np.random.default_rng(0)
    task = SolveMaze()
    batch = task.samples([keyed(0, 0, k) for k in range(SAMPLES)], [k % 4 for k in range(SAMPLES)])
    params = SimParams(end_on_collision=False)
    result = {"workload": f"double T-maze, {GENOMES} genomes x {SAMPLES} samples x {STEPS} cycles", "steps_per_s": {}}
    for name, prog in programs(rng).items():
        # the node under evolution (plain, hybrid) takes random genomes; the rescue shape is fully random already
        genomes = rng.normal(0, 2, (GENOMES, prog.evolve_length))
        result["steps_per_s"][name] = round(rate(prog, genomes, batch, params, args.repeat))
    plain = result["steps_per_s"]["plain"]
    result["ratio_to_plain"] = {k: round(v / plain, 3) for k, v in result["steps_per_s"].items()}
    result["hybrid_within_2x"] = result["ratio_to_plain"]["hybrid"] >= 0.5
    if args.parts:
        fwd = compile_program(Node("forward", KIND_PREPROGRAMMED, [], 0, params=np.array([0.9, 0.9]), pp=PP_LINEAR))
        none = np.zeros((GENOMES, 0))
        cases = {
            "controller costs nothing": params,
            "and no IR noise": dataclasses.replace(params, ir_noise=False),
            "and no ray reaches a wall": dataclasses.replace(params, ir_noise=False, ir_range=1e-4),
        }
        result["ns_per_step"] = {"plain": round(1e9 / plain)}
        for name, prm in cases.items():
            result["ns_per_step"][name] = round(1e9 / rate(fwd, none, batch, prm, args.repeat))
    if args.json:
        print(json.dumps(result))
        return
    print(result["workload"])
    for k, v in result["steps_per_s"].items():
        print(f"  {k:7s} {v / 1e6:6.2f} M robot steps/s  ({result['ratio_to_plain'][k]:.2f} x plain)")
    print(f"  hybrid within 2x of plain: {result['hybrid_within_2x']}")
    for k, v in result.get("ns_per_step", {}).items():
        print(f"  {k:26s} {v:6d} ns a step")


if __name__ == "__main__":
    main()
