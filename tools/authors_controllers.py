"""The authors' own evolved rescue controllers, run in hevo's tasks: a check of hevo against controllers evolved
in the paper's code, not in hevo.

JBotEvolver's StatsMain.java (88ef2e6, "Initial import", 2013-02-01) keeps two whole evolved rescue controllers in
comments (its lines 71 and 73) as configuration text: an Exit Room network (4-10-2), a Solve Maze arbitrator
(6-10-3) and a Return to Room arbitrator (4-10-3), each arbitrator over its own Follow Wall, Turn Left and Turn
Right (4-3-2), every network with its weights; the main arbitrator's weights are not there.  Line 73's two
arbitrators share one set of primitives, as Fig. 4 does; line 71's Return to Room has turns of its own.  They
may be earlier than the paper's final runs (REFERENCE: "may differ from the final runs").

This tool reads them from a JBotEvolver clone (their weights are not copied into hevo), writes each as a
trained result of examples/rescue-fig4's node of the same place in a scratch copy of that tree, and scores it
as `hevo` post-evaluates (100 samples per configuration, on the selection's samples and on fresh ones), under
the tree's rules (collisions end samples) and with collisions not ending them.  With `--jbot`, the Solve Maze
stack also runs beside JBotEvolver d9539d0 in the double T-maze's four light configurations, noise off
(tools/jbot_compare.py's harness); with `--jbot-noisy` (a build with JBotEvolver's noise) JBotEvolver post-evaluates
it, and examples/rescue-fig4's own Solve Maze, as the authors' solve_maze_preprogrammed.conf has it run: the
check that a controller evolved in hevo does in the paper's code what it does in hevo.

    python tools/authors_controllers.py --checkout JBOTEVOLVER_CLONE
    tools/jbotevolver/build.sh JBOTEVOLVER_CLONE /tmp/jbot
    python tools/authors_controllers.py --checkout JBOTEVOLVER_CLONE --jbot /tmp/jbot
    tools/jbotevolver/build.sh JBOTEVOLVER_CLONE /tmp/jbot-noisy noisy
    python tools/authors_controllers.py --checkout JBOTEVOLVER_CLONE --jbot /tmp/jbot --jbot-noisy /tmp/jbot-noisy

Figures measured with it: docs/simulator.md, "The authors' own controllers".
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TREE = ROOT / "examples" / "rescue-fig4"
SOURCE = ("88ef2e6", "JBotEvolver/src/evolutionaryrobotics/mains/StatsMain.java", (71, 73))
# the sub-controllers' names in the authors' configuration -> the Fig. 4 tree's nodes
NODES = {
    "roomsolver": "exit-room",
    "mazesolver": "solve-maze",
    "goback": "return-to-room",
    "corridor": "follow-wall",
    "leftturn": "turn-left",
    "rightturn": "turn-right",
}
PRIMITIVES = ("corridor", "leftturn", "rightturn")
SOLVE_MAZE_STEPS = 1000
# tools/jbot_compare.py's noise-free settings -> solve_maze_preprogrammed.conf's (d9539d0)
NOISE = (
    ("offsetnoise=0,", "offsetnoise=0.05,"),
    ("noiseenabled=0", "noiseenabled=1"),
    ("randomizeorientation=0,randomizex=0,randomizey=0,widthchange=0",
     "randomizeorientation=20,randomizex=0.05,randomizey=0.05,widthchange=0.01"),
)  # fmt: skip


def parse_arguments(text: str) -> dict:
    """JBotEvolver's argument text (`key=value,key=(nested,...)`, whitespace ignored) as nested dicts; a
    parenthesised value that is a plain list (`weights=(1.0,-2.5)`) stays a string."""
    s = "".join(text.split())

    def closing(i: int) -> int:
        depth = 0
        for j in range(i, len(s)):
            depth += {"(": 1, ")": -1}.get(s[j], 0)
            if depth == 0:
                return j
        raise ValueError(f"unbalanced parentheses from {s[i : i + 40]!r}")

    def block(lo: int, hi: int) -> dict:
        out, i = {}, lo
        while i < hi:
            k = s.index("=", i)
            if s[k + 1] == "(":
                j = closing(k + 1)
                inner = s[k + 2 : j]
                out[s[i:k]] = block(k + 2, j) if "=" in inner else inner
            else:
                j = k + 1
                while j < hi and s[j] != ",":
                    j += 1
                out[s[i:k]] = s[k + 1 : j]
            i = j + 1 if s[j : j + 1] == ")" else j
            i += 1  # the comma
        return out

    return block(0, len(s))


def genes(net: dict) -> list[float]:
    return [float(v) for v in net["weights"].split(",")]


def authors_controllers(checkout: Path) -> dict[int, dict]:
    """Each comment line's controller, parsed: {line: arguments}."""
    rev, path, lines = SOURCE
    src = subprocess.run(["git", "-C", str(checkout), "show", f"{rev}:{path}"], capture_output=True, text=True,
                         check=True).stdout.splitlines()  # fmt: skip
    out = {}
    for n in lines:
        line = src[n - 1].strip()
        start = line.index('"') + 1
        out[n] = parse_arguments(line[start : line.rindex('"')].replace("--controllers", "", 1))
    return out


def stacks(ctrls: dict[int, dict]) -> list[tuple[str, dict[str, list[float]]]]:
    """The genomes to score, as sets of Fig. 4 nodes that can share one tree: each arbitrator with its primitives
    (Solve Maze with Exit Room too), merged where they agree on every node they both have."""
    groups: list[tuple[list[str], dict[str, list[float]]]] = []
    for n, c in ctrls.items():
        subs = c["subcontrollers"]
        for arb in ("mazesolver", "goback"):
            kids = subs[arb]["subcontrollers"]
            nodes = {NODES[arb]: genes(subs[arb]), **{NODES[p]: genes(kids[p]) for p in PRIMITIVES}}
            if arb == "mazesolver":
                nodes[NODES["roomsolver"]] = genes(subs["roomsolver"])
            for sources, group in groups:
                if all(group.get(k, g) == g for k, g in nodes.items()):
                    group.update(nodes)
                    sources.append(f"line {n}'s {arb}")
                    break
            else:
                groups.append(([f"line {n}'s {arb}"], nodes))
    return [(", ".join(sources), nodes) for sources, nodes in groups]


def scratch_tree(where: Path, nodes: dict[str, list[float]]) -> Path:
    """A copy of examples/rescue-fig4 whose trained results hold `nodes`' genomes (hashes and keys renewed)."""
    from hevo.pipeline import Resolver, content_hash
    from hevo.tree import load_tree

    shutil.copy(TREE / "tree.yaml", where / "tree.yaml")
    shutil.copytree(TREE / "trained", where / "trained")
    for name, g in nodes.items():
        p = where / "trained" / f"{name}.json"
        r = json.loads(p.read_text())
        if len(r["genome"]) != len(g):
            raise SystemExit(f"{name}: the authors' network has {len(g)} genes, hevo's node {len(r['genome'])}")
        r["genome"], r["hash"] = g, content_hash([r["layout"], g])
        p.write_text(json.dumps(r))
    # renew the keys they are valid under, children first: the arbitrators' children changed, and a primitive's
    # task may have changed since this tree's result was evolved (the turns' configurations, 2026-12-25)
    renew = {*nodes, "solve-maze", "return-to-room"}
    for name in [n for n in load_tree(where / "tree.yaml").order() if n in renew]:
        p = where / "trained" / f"{name}.json"
        r = json.loads(p.read_text())
        r["key"] = Resolver(load_tree(where / "tree.yaml")).key(name)
        p.write_text(json.dumps(r))
    return where / "tree.yaml"


def solve_rates(tree_path: Path, name: str, end_on_collision: bool) -> tuple[float, float]:
    """The node's solve rate on its post-evaluation samples and on fresh ones, 100 per configuration."""
    from hevo.evaluate import Subject, evaluate, posteval_samples
    from hevo.pipeline import Resolver
    from hevo.tree import load_tree

    tree = load_tree(tree_path)
    spec = tree.nodes[name]
    task = spec.model_copy(update={"task_options": {**spec.task_options, "end_on_collision": end_on_collision}})
    sub = Subject(spec, task.make_task(), Resolver(tree).program(name))
    return tuple(float(evaluate(sub, np.zeros((1, 0)), posteval_samples(sub, 100, fresh)).solved[0].mean())
                 for fresh in (False, True))  # fmt: skip


def solve_maze_conf(nodes: dict[str, list[float]], noisy: bool = False) -> str:
    """JBotEvolver's configuration of the double T-maze (tools/jbot_compare.py's, noise and start randomisation
    off) with the authors' Solve Maze stack as the controller; `noisy` puts back solve_maze_preprogrammed.conf's
    noise and randomisation (d9539d0: IR offset noise 0.05, noise enabled, heading +-20 degrees, position +-0.05 m,
    width +-0.01 m)."""
    import jbot_compare as J

    nn = "evolutionaryrobotics.neuralnetworks."
    ir_in = f"EpuckIRNNInput=(classname={nn}inputs.EpuckIRNNInput,id=1)"

    def primitive(key: str, g: list[float]) -> str:
        return (f"{key}=(classname={nn}NeuralNetworkController,network=(classname={nn}CTRNNMultilayer,hiddennodes=3,"
                f"inputs=({ir_in}),outputs=(TwoWheelNNOutput=(classname={nn}outputs.TwoWheelNNOutput,id=1))),"
                f"weights=({','.join(repr(v) for v in g)}))")  # fmt: skip

    kids = ",".join(primitive(k, nodes[NODES[k]]) for k in PRIMITIVES)
    controller = (f"--controllers classname={nn}BehaviorController,network=(classname={nn}CTRNNMultilayer,"
                  f"hiddennodes=10,inputs=({ir_in}{J.LIGHT_INPUT}),outputs=(SimpleNNOutput=(classname="
                  f"{nn}outputs.SimpleNNOutput,numberofoutputs=3))),subcontrollers=({kids})\n")  # fmt: skip
    stem, n, paths, mirror, _ = J.CASES["solve-maze"]
    text = J.CONF.format(hidden=10, steps=SOLVE_MAZE_STEPS, maze=stem, n=n, paths=paths, mirror=mirror,
                         light_sensor=J.LIGHT_SENSOR, light_input=J.LIGHT_INPUT)  # fmt: skip
    if noisy:
        for off, on in NOISE:
            if off not in text:
                raise SystemExit(f"tools/jbot_compare.py's configuration has no {off!r} to turn on")
            text = text.replace(off, on)
    lines = text.splitlines(keepends=True)
    s = next(i for i, ln in enumerate(lines) if ln.startswith("--controllers"))
    e = next(i for i in range(s + 1, len(lines)) if lines[i].startswith("--"))
    return "".join(lines[:s]) + controller + "".join(lines[e:])


def java(jbot: Path, main: str, conf_text: str, genome: list[float], args: list[str]) -> list[str]:
    """A runner of tools/jbotevolver/ on a configuration and a genome, `args` naming them "CONF" and "GENOME"."""
    with tempfile.TemporaryDirectory() as d:
        conf, gfile = Path(d) / "run.conf", Path(d) / "genome.txt"
        conf.write_text(conf_text)
        gfile.write_text(",".join(repr(v) for v in genome))
        cp = (jbot / "classpath.txt").read_text().strip()
        argv = [{"CONF": str(conf), "GENOME": str(gfile)}.get(a, a) for a in args]
        res = subprocess.run(["java", "-cp", cp, main, *argv], cwd=jbot, capture_output=True, text=True,
                             timeout=1800, check=True)  # fmt: skip
    return res.stdout.splitlines()


def jbot_posteval(jbot: Path, nodes: dict[str, list[float]], samples: int = 100) -> tuple[float, list[float]]:
    """The Solve Maze stack post-evaluated by JBotEvolver d9539d0 with its noise (a build with `noisy`) as its
    PostEvaluationTask does (solve_maze_preprogrammed.conf: 4 configurations x `samples`, sample i seeded
    Random(i), solved when the fitness exceeds 1): the solve rate, and each configuration's."""
    conf = solve_maze_conf(nodes, noisy=True)
    lines = java(jbot, "PostEval", conf, nodes["solve-maze"], ["CONF", "GENOME", "4", str(samples)])
    rows = np.array([[float(v) for v in ln.split()] for ln in lines if ln[:1].isdigit()])
    solved = rows[:, 2] > 1.0
    return float(solved.mean()), [float(solved[rows[:, 0] == c].mean()) for c in range(4)]


def jbot_posteval_primitive(jbot: Path, task: str, genome: list[float], samples: int = 100) -> tuple[float, int]:
    """A 4-3-2 primitive post-evaluated by JBotEvolver d9539d0 (a `noisy` build) in its task's mazes as the
    authors' conf_examples (left_primitive.conf, corridor_primitive.conf) have it: path 0 of each maze, its noise
    and randomisation.  Returns the solve rate and the number of configurations."""
    import jbot_compare as J

    stem, n, paths, mirror, _ = J.CASES[task]
    conf = J.CONF.format(hidden=3, steps=300, maze=stem, n=n, paths=paths, mirror=mirror, light_sensor="",
                         light_input="")  # fmt: skip
    for off, on in NOISE:
        conf = conf.replace(off, on)
    lines = java(jbot, "PostEval", conf, genome, ["CONF", "GENOME", str(n * paths), str(samples)])
    rows = np.array([[float(v) for v in ln.split()] for ln in lines if ln[:1].isdigit()])
    return float((rows[:, 2] > 1.0).mean()), n * paths


def path0_rates(name: str, result: dict) -> tuple[float, float, float]:
    """A primitive's stored post-evaluation over the configurations on path 0 of their maze (JBotEvolver's):
    the selected run's solve rate, the mean over runs and the best run's."""
    from hevo.tasks.maze import maze_configs, split_entry
    from hevo.tree import load_tree

    task = load_tree(TREE / "tree.yaml").nodes[name].make_task()
    p = result["posteval"]
    configs = task.configs
    if p["configs"] != len(configs):  # evolved before the turns took path 0 only: every path of each maze
        configs = maze_configs([split_entry(m)[0] for m in task.opts.mazes], mirror=task.mirror)
    first = np.array([configs[c].path == 0 for c in p["posteval_configs"]])
    rates = {r["run"]: float(np.mean(np.asarray(r["per_config_solve_rate"])[first])) for r in p["runs"]}
    return rates[result["run"]], float(np.mean(list(rates.values()))), max(rates.values())


def side_by_side(jbot: Path, nodes: dict[str, list[float]], tree_path: Path) -> None:
    """The Solve Maze stack in JBotEvolver d9539d0 and in hevo, noise off, the four light configurations."""
    import jbot_compare as J

    from hevo.evaluate import Subject
    from hevo.pipeline import Resolver
    from hevo.sim.kernel import simulate
    from hevo.sim.world import SampleBuilder
    from hevo.tree import load_tree

    conf_text = solve_maze_conf(nodes)
    paths, steps = J.CASES["solve-maze"][2], SOLVE_MAZE_STEPS
    tree = load_tree(tree_path)
    spec = tree.nodes["solve-maze"]
    task = spec.make_task()
    sub = Subject(spec, task, Resolver(tree).program("solve-maze"))
    print("\nSolve Maze stack, noise off: JBotEvolver d9539d0 and hevo in the four light configurations")
    print(f"  {'config':>6} {'end step':>12} {'fitness':>18} {'poses apart (m)':>16} {'first apart':>12}")
    for maze in range(4):
        lines = java(jbot, "SideBySide", conf_text, nodes["solve-maze"], ["CONF", str(maze), "GENOME"])
        rows = [int(v) for v in lines[0].split()[1:]]
        light_rows = [int(v) for v in lines[1].split()[1:]]
        table = np.array([[float(v) for v in ln.split()] for ln in lines[3:] if ln[:1].isdigit()])
        cfg = [k for k, c in enumerate(task.configs) if c.path < paths][maze]
        b = SampleBuilder()
        task._add(b, J.Midpoints(), cfg, 4)
        batch = b.build()
        batch.ir_rows[0], batch.ir_offsets[0] = rows, 0.0
        batch.seeds[0] = J.light_seed(light_rows)
        params = replace(task.sim_params(), ir_noise=False, wheel_noise=0.0)
        out, rec = simulate(np.zeros((1, 0)), batch, program=sub.program, steps=steps, params=params, record=1)
        h_steps, j_steps = int(out.steps[0]), len(table)
        m = min(h_steps, j_steps)
        apart = np.abs(rec.poses[0, :m, :2] - table[:m, 1:3]).max(axis=1)
        first = np.flatnonzero(apart > 1e-5)
        h_fit, j_fit = float(task.fitness(out, batch, steps)[0]), float(table[-1, -1])
        print(f"  {maze:>6} {h_steps:>5} / {j_steps:<5} {h_fit:>8.4f} / {j_fit:<8.4f} {apart.max():>16.4f} "
              f"{(str(first[0]) if first.size else '-'):>12}")  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--checkout", type=Path, required=True, help="a clone of github.com/BioMachinesLab/jbotevolver")
    ap.add_argument("--jbot", type=Path, help="tools/jbotevolver/build.sh's output: also run Solve Maze beside it")
    ap.add_argument("--jbot-noisy", type=Path, metavar="DIR", help="build.sh CHECKOUT DIR noisy: JBotEvolver posteval")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT / "tools"))
    ours = {p.stem: json.loads(p.read_text()) for p in (TREE / "trained").glob("*.json")}
    print("Post-evaluation solve rates, 100 samples per configuration: on the selection's samples / on fresh ones")
    for label, nodes in stacks(authors_controllers(args.checkout)):
        print(f"\n{label}:\n  {'node':<16} {'collisions end':>16} {'collisions go on':>18}")
        with tempfile.TemporaryDirectory() as d:
            tree_path = scratch_tree(Path(d), nodes)
            for name in nodes:
                a, b = (solve_rates(tree_path, name, end) for end in (True, False))
                print(f"  {name:<16} {a[0]:>7.1%} / {a[1]:<6.1%} {b[0]:>8.1%} / {b[1]:<6.1%}")
            if args.jbot and "exit-room" in nodes:
                side_by_side(args.jbot, nodes, tree_path)
            if args.jbot_noisy and "exit-room" in nodes:
                rate, per = jbot_posteval(args.jbot_noisy, nodes)
                print(f"\nSolve Maze post-evaluated by JBotEvolver d9539d0, its noise and randomisation "
                      f"(solve_maze_preprogrammed.conf), 100 samples per configuration: {rate:.1%} "
                      f"({' '.join(f'{r:.0%}' for r in per)})")  # fmt: skip
    print("\nexamples/rescue-fig4's own selected results (collisions end samples):")
    for name in NODES.values():
        r = ours[name]
        print(f"  {name:<16} {r['best_solve_rate']:>7.1%} / {r.get('fresh_solve_rate', float('nan')):<6.1%}")
    if args.jbot_noisy:
        rate, per = jbot_posteval(args.jbot_noisy, {n: ours[n]["genome"] for n in ours})
        print(f"  its Solve Maze post-evaluated by JBotEvolver d9539d0 as above: {rate:.1%} "
              f"({' '.join(f'{r:.0%}' for r in per)})")  # fmt: skip
        for name in ("follow-wall", "turn-left", "turn-right"):
            rate, n = jbot_posteval_primitive(args.jbot_noisy, name, ours[name]["genome"])
            sel, mean, best = path0_rates(name, ours[name])
            print(f"  its {name} post-evaluated by JBotEvolver d9539d0 ({n} configurations, path 0 of each maze): "
                  f"{rate:.1%}; hevo's post-evaluation of the same configurations {sel:.1%} (its runs: mean "
                  f"{mean:.1%}, best {best:.1%})")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
