"""Reproduce the paper's experiments and write docs/reproduction.md beside the paper's figures.

    python tools/reproduce.py                     # the example trees as shipped (cached results are reused)
    python tools/reproduce.py --scale paper       # 10 runs x 100 genomes x 50 samples, post-evaluation 100
    python tools/reproduce.py --scale smoke --report /tmp/r.md --images /tmp/img   # seconds; checks the tool

`shipped` evolves whatever in examples/*/tree.yaml is missing or stale, into the examples' own `trained/`
directories (so the committed results are what the report shows); other scales write their results under
runs/reproduce-SCALE/ and leave the examples untouched.  For each experiment the report gives every node's
post-evaluation (best and mean over runs, runs above 80 % and 89 %; the best run again on fresh samples it
was not selected on), the paper's figures where its text gives
them, the rescue's break-down by sub-task, the cleaning fitness per dust configuration and crossings, and the
evolution wall time on this machine; plus fitness trajectories (like Fig. 5), box plots (like Fig. 9) and a
few post-evaluation trajectories in their arena.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hevo import plots  # noqa: E402
from hevo.config import NodeConfig  # noqa: E402
from hevo.controller.preprogrammed import PushButton  # noqa: E402
from hevo.evaluate import Subject, evaluate, posteval_samples  # noqa: E402
from hevo.evolve import load_run  # noqa: E402
from hevo.pipeline import DONE, Resolver, evolve_tree, read_result, with_overrides  # noqa: E402
from hevo.posteval import milestone_rates  # noqa: E402
from hevo.sim.world import REACHED_GOAL  # noqa: E402
from hevo.tasks.rooms import PATTERNS  # noqa: E402
from hevo.tree import PreprogrammedConfig, Tree, load_tree  # noqa: E402
from tools.spread import wilson  # noqa: E402

# cleaning reuses a rescue node: after it; the next five are the paper's trees under its rules, evolved across
# sessions: reported as far as they are done (cleaning-fig8 reuses a rescue-fig4 node); the last is Fig. 8 with
# the push button charged as JBotEvolver's code does in evolution (reusing cleaning-fig8's and rescue-fig4's nodes)
EXPERIMENTS = (
    "tmaze-hybrid", "rescue", "monolithic", "cleaning", "rescue-fig4", "tmaze-fig6", "cleaning-fig8", "monolithic-ga",
    "monolithic-neat", "cleaning-fig8-free-press",
)  # fmt: skip
SCALES = {
    "shipped": {},
    "paper": {"runs": 10, "population": 100, "samples": 50, "posteval": 100},
    "smoke": {"runs": 2, "generations": 2, "population": 6, "elites": 2, "samples": 2, "posteval": 2},
}
# What the paper's text reports (the per-node numbers of Figs. 4, 6 and 8 are in the figures, not the text).
PAPER = {
    "tmaze-hybrid": {
        "solve-maze": "mean 50 % (± 31 %), best 93 %, 3 of 10 runs ≥ 80 %",
    },
    "rescue": {
        "exit-room": "2 of 10 runs > 90 %",
        "turn-left": "mean 55 % in its 10 mazes (hevo's: their turning paths and 2 side-branch mazes, late starts)",
        "turn-right": "mean 65 % (mazes as Turn Left's)",
        "rescue": "best 94 %, 7 of 10 runs > 89 %; real robot 22 / 24",
    },
    "monolithic": {"monolithic": "left the room 92 %, correct maze exit 51 %, whole task 17 % (mean of runs)"},
    "cleaning": {"main": "fitness 28 ± 8 (mean of runs), best 29 ± 6; 2.86 crossings per sample"},
    "rescue-fig4": {
        "exit-room": "2 of 10 runs > 90 %",
        "turn-left": "mean 55 %",
        "turn-right": "mean 65 %",
        "rescue": "best 94 %, 7 of 10 runs > 89 %; real robot 22 / 24",
    },
    "tmaze-fig6": {"solve-maze": "mean 50 % (± 31 %), best 93 %, 3 of 10 runs ≥ 80 %"},
    "cleaning-fig8": {"main": "fitness 28 ± 8 (mean of runs), best 29 ± 6; 2.86 crossings per sample"},
    "cleaning-fig8-free-press": {"main": "fitness 28 ± 8 (mean of runs), best 29 ± 6; 2.86 crossings per sample"},
    "monolithic-ga": {"monolithic": "left the room 92 %, correct maze exit 51 %, whole task 17 % (mean of runs)"},
    "monolithic-neat": {
        "monolithic": "NEAT: left the room 77 %, correct maze exit 19 %, whole task 0 % (mean of runs)"
    },
}
# the two-rooms configurations: 0 the random dust rate of evolution (the paper's 28 ± 8), 1-5 Fig. 9's fixed rates
DUST_RATES = ("random", *(f"{a}:{b}" for a, b in PATTERNS))
PAPER_WHOLE_TASK = {"monolithic": "17 % (mean of runs)", "monolithic-ga": "17 % (mean of runs)",
                    "monolithic-neat": "0 % (mean of runs)"}  # fmt: skip


def above(level: float) -> Callable[[dict], int]:
    return lambda row: sum(r > level for r in row["run_solve_rates"])


def judge_best(target: float, runs: int = 0, eighty: bool = False) -> Callable[[dict, dict], tuple[str, bool]]:
    """The selected run on fresh samples reaches the paper's best, and as many runs as the paper's pass 89 %
    (the count shown: runs > 89 %, or ≥ 80 % where the paper counts those)."""

    def judge(row: dict, part: dict) -> tuple[str, bool]:
        n = above(0.89)(row)
        count = f"{row['above80']} of {row['runs']} runs ≥ 80 %" if eighty else f"{n} of {row['runs']} runs > 89 %"
        text = f"best {pct(row['fresh'])} on fresh samples, mean {pct(row['mean'])}, {count}"
        return text, row["fresh"] >= target and n >= runs

    return judge


def judge_runs(level: float, runs: int) -> Callable[[dict, dict], tuple[str, bool]]:
    def judge(row: dict, part: dict) -> tuple[str, bool]:
        n = above(level)(row)
        return f"{n} of {row['runs']} runs > {100 * level:.0f} % (best {pct(row['fresh'])} on fresh samples)", n >= runs

    return judge


def judge_mean(paper: float, baseline: bool = False) -> Callable[[dict, dict], tuple[str, bool]]:
    """A primitive's mean of runs no more than 10 points under the paper's; a baseline's no more than 10 over
    (it must fail as the paper's did)."""

    def judge(row: dict, part: dict) -> tuple[str, bool]:
        m = row["mean"]
        return f"mean {pct(m)} ± {100 * row['sd']:.1f}", (m <= paper + 0.10) if baseline else (m >= paper - 0.10)

    return judge


def judge_cleaning(row: dict, part: dict) -> tuple[str, bool]:
    """On samples drawn as evolution drew them (a random dust rate), where the paper measured its figures; a
    result post-evaluated on the fixed rates only cannot be judged."""
    spots = row.get("mean_fitness_random")
    cross = part.get("crossings_random")
    if spots is None or cross is None:
        return f"{row['mean_fitness']:.1f} spots (mean of runs, fixed dust rates only)", False
    text = f"{spots:.1f} spots (mean of runs), {cross:.2f} crossings per sample, random dust rates"
    return text, spots >= 28 and cross >= 2.86


@dataclasses.dataclass(frozen=True)
class Claim:
    """One of the paper's figures, the tree and node that reproduce it, and the rule that says whether they do."""

    figure: str
    tree: str
    node: str
    paper: str
    rule: str
    judge: Callable[[dict, dict], tuple[str, bool]]  # (the node's row, its tree's summary) -> (measured, holds)


CLAIMS = (
    Claim("Figs. 4-5: rescue, hierarchical (§5.2)", "rescue-fig4", "rescue", "best 94 %, 7 of 10 runs > 89 %",
          "best run ≥ 94 % on fresh samples, ≥ 7 runs > 89 %", judge_best(0.94, 7)),
    Claim("Exit Room (§5.2.1)", "rescue-fig4", "exit-room", "2 of 10 runs > 90 %", "≥ 2 runs > 90 %",
          judge_runs(0.90, 2)),
    Claim("Turn Left (§5.2.2)", "rescue-fig4", "turn-left", "mean 55 %", "mean ≥ 45 %", judge_mean(0.55)),
    Claim("Turn Right (§5.2.2)", "rescue-fig4", "turn-right", "mean 65 %", "mean ≥ 55 %", judge_mean(0.65)),
    Claim("Fig. 6: hybrid double T-maze (§6.1)", "tmaze-fig6", "solve-maze",
          "best 93 %, mean 50 % (± 31 %), 3 of 10 runs ≥ 80 %", "best run ≥ 93 % on fresh samples",
          judge_best(0.93, eighty=True)),
    Claim("Monolithic GA (§5.1)", "monolithic-ga", "monolithic", "whole task 17 % (mean of runs)",
          "mean ≤ 27 %: as far below the hierarchy", judge_mean(0.17, baseline=True)),
    Claim("Monolithic NEAT (§5.1)", "monolithic-neat", "monolithic", "whole task 0 % (mean of runs)",
          "mean ≤ 10 %", judge_mean(0.0, baseline=True)),
    Claim("Figs. 8-9: cleaning (§7.1)", "cleaning-fig8", "main", "28 ± 8 spots (mean of runs), 2.86 crossings",
          "≥ 28 spots and ≥ 2.86 crossings", judge_cleaning),
    Claim("Figs. 8-9: cleaning, a press charged its one cycle as in JBotEvolver's evolution (a deviation)",
          "cleaning-fig8-free-press", "main", "28 ± 8 spots (mean of runs), 2.86 crossings",
          "≥ 28 spots and ≥ 2.86 crossings", judge_cleaning),
)  # fmt: skip


def figures_section(summary: dict) -> tuple[list[str], list[dict]]:
    """Whether each of the paper's figures is reproduced: the table at the top of the report."""
    md = ["\n## The paper's figures\n",
          "Each figure's rule is stated beside it; a node still being evolved says how far it is.  Where a figure "
          "is not reproduced, examples/<tree>/NOTES.md says what has been measured of why.\n",
          "| figure | tree | paper | measured | rule | reproduced |", "|---|---|---|---|---|---|"]  # fmt: skip
    out = []
    for c in CLAIMS:
        part = summary.get(c.tree)
        row = next((r for r in part["rows"] if r["node"] == c.node), None) if part else None
        if row is None:
            measured, verdict = "not in this report", "—"
        elif "best" not in row:
            measured, verdict = row["detail"], "not yet"
        else:
            measured, ok = c.judge(row, part)
            verdict = "**yes**" if ok else "no"
        md.append(f"| {c.figure} | {c.tree} | {c.paper} | {measured} | {c.rule} | {verdict} |")
        out.append({"figure": c.figure, "tree": c.tree, "node": c.node, "paper": c.paper, "measured": measured,
                    "rule": c.rule, "reproduced": verdict.strip("*")})  # fmt: skip
    return md, out


def scaled(tree: Tree, scale: str, work: Path) -> Tree:
    over = dict(SCALES[scale])
    pe = over.pop("posteval", None)
    if not over and pe is None:
        return tree
    tree = with_overrides(tree, **over)
    if pe is not None:
        for name, spec in tree.nodes.items():
            if isinstance(spec, NodeConfig):
                posteval = spec.posteval.model_copy(update={"samples": pe})
                tree.nodes[name] = spec.model_copy(update={"posteval": posteval})
    out = work / f"reproduce-{scale}" / tree.name
    return dataclasses.replace(tree, results_dir=out / "trained", work_dir=out / "work")


def run_seconds(res: Resolver, name: str, result: dict) -> float | None:
    if "evolution_seconds" in result:
        return float(result["evolution_seconds"])
    out = res.work_dir(name)
    states = [load_run(out, r) for r in range(len(result["posteval"]["runs"]))]
    if any(s is None for s in states):
        return None
    return float(sum(s.history["seconds"].sum() for s in states))


def node_rows(tree: Tree, res: Resolver) -> list[dict]:
    rows = []
    for name in tree.order():
        spec = tree.nodes[name]
        st = res.status(name)
        if not isinstance(spec, NodeConfig) or st.state != DONE:  # preprogrammed, or still to be evolved
            state = "" if st.state == DONE else f"{st.state}: "
            rows.append({"node": name, "kind": getattr(spec, "kind", st.kind), "detail": state + st.detail})
            continue
        r = read_result(tree, name)
        runs = r["posteval"]["runs"]
        rates = np.array([x["solve_rate"] for x in runs])
        fits = np.array([x["fitness_mean"] for x in runs])
        cfgs = r["posteval"].get("posteval_configs", [])
        random_rate = (  # the two rooms' fitness where evolution's dust rates are drawn (configuration 0)
            float(np.mean([x["per_config_fitness"][cfgs.index(0)] for x in runs]))
            if spec.task == "two-rooms" and 0 in cfgs
            else None
        )
        ev = spec.evolution
        n = r["posteval"]["samples_per_config"] * r["posteval"]["configs"]
        rows.append({
            "node": name, "kind": spec.kind, "task": spec.task, "scale": f"{ev.runs} × {ev.generations} gen × "
            f"{ev.population} × {ev.samples}", "best": r["best_solve_rate"],
            "best_interval": list(wilson(round(r["best_solve_rate"] * n), n)), "mean": float(rates.mean()),
            "sd": float(rates.std()), "above80": int((rates >= 0.8).sum()), "above89": int((rates > 0.89).sum()),
            "runs": len(runs), "best_fitness": r["posteval"].get("best_fitness", float(fits.max())),
            "mean_fitness": float(fits.mean()), "sd_fitness": float(fits.std()), "seconds": run_seconds(res, name, r),
            "mean_fitness_random": random_rate,
            "selected": r["run"], "history": r["history"], "rates": rates, "fits": fits,
            "select_by": r["posteval"].get("select_by", "solve_rate"), "fresh": fresh_rate(tree, res, name, r),
        })  # fmt: skip
    return rows


def fresh_rate(tree: Tree, res: Resolver, name: str, result: dict) -> float:
    """The selected run's solve rate on fresh samples: from the result file (hevo >= 0.2 scores it when it
    selects), else its genome scored here on the fresh set, as many samples as the selection had."""
    if result.get("fresh_solve_rate") is not None:
        return float(result["fresh_solve_rate"])
    subject = res.subject(name)
    batch = posteval_samples(subject, result["posteval"]["samples_per_config"], fresh=True)
    ev = evaluate(subject, np.asarray(result["genome"])[None, :], batch)
    return float(ev.solved.mean())


def root_outcomes(tree: Tree, res: Resolver, record: int):
    """The selected controller of the root on fresh samples (as many as its post-evaluation's)."""
    spec = tree.nodes[tree.root]
    subject = Subject(spec, spec.make_task(), res.program())
    batch = posteval_samples(subject, spec.posteval.samples, fresh=True)
    ev = evaluate(subject, np.zeros((1, 0)), batch, record=record)
    return subject, batch, ev


def child_shares(tree: Tree, res: Resolver, name: str, per_config: int = 10) -> dict[str, float]:
    """Share of control cycles each child of an evolved arbitrator held, its selected controller on a few of
    its own post-evaluation samples: which sub-controllers it actually uses, and how."""
    subject = res.subject(name)
    batch = posteval_samples(subject, per_config)
    genome = np.asarray(read_result(tree, name)["genome"])[None, :]
    ev = evaluate(subject, genome, batch, record=batch.size)
    return subject.program.active_shares(ev.recording.leaves)


def budget(tree: Tree) -> float:
    """Control cycles that evolving every evolved node of the tree may simulate (episodes can end earlier)."""
    total = 0.0
    for spec in tree.nodes.values():
        if isinstance(spec, NodeConfig):
            ev = spec.evolution
            total += float(ev.runs) * ev.generations * ev.population * ev.samples * spec.max_steps
    return total


def deviations(tree: Tree) -> dict[str, dict[str, object]]:
    """Per evolved node, the task options it sets against the paper's rule (Options.faithful), and
    `reset_outputs` where an arbitrator zeroes a chosen child's outputs, which JBotEvolver kept; per
    preprogrammed node, a `style` other than JBotEvolver's behaviours, and a push button charged other than the
    paper's real-robot time."""
    out = {}
    for name in tree.order():
        spec = tree.nodes[name]
        if isinstance(spec, PreprogrammedConfig):
            behaviour = spec.make()
            style = getattr(behaviour, "style", "jbotevolver")
            if style != "jbotevolver":
                out[name] = {"style": style}
            elif isinstance(behaviour, PushButton):
                fields = type(behaviour).model_fields
                charge = {k: getattr(behaviour, k) for k in ("duration", "duration_near_wall")}
                if any(v != fields[k].default for k, v in charge.items()):
                    out[name] = charge
        if not isinstance(spec, NodeConfig):
            continue
        dev = spec.make_task().opts.deviations()
        if spec.reset_outputs:
            dev["reset_outputs"] = True
        if dev:
            out[name] = {k: str(v).lower() if isinstance(v, bool) else v for k, v in dev.items()}
    return out


def pct(v: float | None) -> str:
    return "—" if v is None else f"{100 * v:.1f} %"


def interval(lo_hi: list[float]) -> str:
    return f"{100 * lo_hi[0]:.1f}–{100 * lo_hi[1]:.1f}"


def plain(row: dict) -> dict:
    """A node row as the JSON summary keeps it: each run's solve rate, not its fitness history."""
    out = {k: v for k, v in row.items() if k not in ("history", "rates", "fits")}
    if "rates" in row:
        out["run_solve_rates"] = [float(v) for v in row["rates"]]
    return out


def report_experiment(name: str, tree: Tree, images: Path, md: list[str]) -> dict:
    res = Resolver(tree)
    rows = node_rows(tree, res)
    md.append(f"\n## {name}\n")
    md.append(f"Tree: `examples/{name}/tree.yaml` (root `{tree.root}`).\n")
    md.append("| node | kind | task | runs × generations × genomes × samples | best solved (95 % interval) | "
              "best on fresh samples | mean ± sd solved | runs ≥ 80 % | runs > 89 % | fitness best / mean | "
              "evolution wall time | paper |")  # fmt: skip
    md.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    total = 0.0
    for r in rows:
        paper = PAPER.get(name, {}).get(r["node"], "")
        if "best" not in r:
            md.append(f"| {r['node']} | {r['kind']} | {r['detail']} | | | | | | | | | {paper} |")
            continue
        total += r["seconds"] or 0.0
        secs = "—" if r["seconds"] is None else f"{r['seconds'] / 60:.1f} min"
        md.append(
            f"| {r['node']} | {r['kind']} | {r['task']} | {r['scale']} | "
            f"{pct(r['best'])} ({interval(r['best_interval'])}) | {pct(r['fresh'])} | "
            f"{pct(r['mean'])} ± {100 * r['sd']:.1f} | {r['above80']} / {r['runs']} | {r['above89']} / {r['runs']} | "
            f"{r['best_fitness']:.2f} / {r['mean_fitness']:.2f} | {secs} | {paper} |"
        )
    md.append(f"\nEvolution wall time of the whole tree on this machine: {total / 60:.1f} min.\n")
    dev = deviations(tree)
    if dev:
        md.append("**Deviations from the paper's rules** (options these results were evolved with against the "
                  "paper's text; docs/simulator.md says where JBotEvolver's code runs them):\n")  # fmt: skip
        md.extend(f"- `{node}`: {', '.join(f'`{k}: {v}`' for k, v in opts.items())}" for node, opts in dev.items())
        md.append("")
    shares = {r["node"]: child_shares(tree, res, r["node"]) for r in rows if r["kind"] == "evolved-arbitrator"
              and "best" in r}  # fmt: skip
    if shares:
        md.append("Share of control cycles each child held (each arbitrator's selected controller, 10 samples per "
                  "configuration of its own task):\n")  # fmt: skip
        md.extend(f"- {n}: " + ", ".join(f"{c} {pct(v)}" for c, v in sh.items()) for n, sh in shares.items())
        md.append("")
    evolved = {r["node"]: r["history"] for r in rows if "history" in r}
    if evolved:
        plots.fitness_trajectories(evolved, images / f"{name}-fitness.png")
        plots.boxplot({r["node"]: r["rates"] * 100 for r in rows if "rates" in r}, images / f"{name}-solve-rates.png",
                      "solve rate of each run (%)", f"{name}: post-evaluation, every run")  # fmt: skip
    if any("best" not in r and r["kind"].startswith("evolved") for r in rows):
        md.append("The tree is still being evolved; its root's outcomes follow when every node is done.\n")
        if evolved:
            md.append(f"![fitness trajectories]({images.name}/{name}-fitness.png)\n")
            md.append(f"![post-evaluation of every run]({images.name}/{name}-solve-rates.png)\n")
        return {"rows": [plain(r) for r in rows], "child_shares": shares, "deviations": dev}
    spec = tree.nodes[tree.root]
    n_cfg = len(spec.make_task().posteval_configs)
    subject, batch, ev = root_outcomes(tree, res, record=(min(4, n_cfg) - 1) * spec.posteval.samples + 1)
    out = ev.outcomes
    extra: dict = {}
    if subject.task.phases:  # the rescue: how far each sample got
        left, found = milestone_rates(out.phase, subject.task.milestones)
        done = float((out.status == REACHED_GOAL).mean())
        md.append(f"Selected controller on {batch.size} fresh samples: left the room {pct(left)}, "
                  f"found the teammate {pct(found)}, brought it back (whole task) {pct(done)}.\n")  # fmt: skip
        extra = {"left_room": left, "found_teammate": found, "completed": done}
        post = read_result(tree, tree.root)["posteval"]
        if post.get("fresh_mean_milestone_rates"):  # the paper's figures for the monolithic network (§5.1)
            extra["mean_of_runs"] = [*post["fresh_mean_milestone_rates"], post["fresh_mean_solve_rate"]]
    if subject.task.select_by == "fitness":  # cleaning: fitness per dust configuration (Fig. 9)
        fit = ev.fitness[0]
        groups = {DUST_RATES[c]: fit[batch.cfg == c] for c in subject.task.posteval_configs}
        random_rate = batch.cfg == 0
        cells = ", ".join(f"{k}: {v.mean():.1f} ± {v.std():.1f}" for k, v in groups.items())
        at_random = f" ({out.crossings[random_rate].mean():.2f} at random rates)" if random_rate.any() else ""
        md.append(f"Selected controller, spots cleaned per sample by dust rate (start room : other room): {cells}; "
                  f"crossings per sample {out.crossings.mean():.2f}{at_random}.\n")  # fmt: skip
        plots.boxplot(groups, images / f"{name}-cleaning.png", "spots cleaned", "cleaning: per dust rate (Fig. 9)")
        md.append(f"![spots cleaned per configuration]({images.name}/{name}-cleaning.png)\n")
        extra = {"fitness_by_config": {k: float(v.mean()) for k, v in groups.items()},
                 "crossings": float(out.crossings.mean())}  # fmt: skip
        if random_rate.any():
            extra["crossings_random"] = float(out.crossings[random_rate].mean())
    # a few trajectories: one sample of each configuration
    pick = []
    for c in subject.task.posteval_configs[:4]:
        idx = np.flatnonzero(batch.cfg == c)
        if idx.size:
            pick.append(int(idx[0]))
    plots.arena(batch, ev.recording.poses, pick, images / f"{name}-trajectories.png",
                f"{name}: selected controller, fresh samples")  # fmt: skip
    md.append(f"![fitness trajectories]({images.name}/{name}-fitness.png)\n")
    md.append(f"![post-evaluation of every run]({images.name}/{name}-solve-rates.png)\n")
    md.append(f"![trajectories]({images.name}/{name}-trajectories.png)\n")
    return {"rows": [plain(r) for r in rows], "child_shares": shares, "deviations": dev, **extra}


# (monolithic baseline, hierarchy) set side by side, and the rules both were evolved under
MONOLITHIC_PAIRS = (
    ("monolithic", "rescue", "hevo 0.1's rules, reduced scale"),
    ("monolithic-ga", "rescue-fig4", "the paper's rules and scale"),
    ("monolithic-neat", "rescue-fig4", "the paper's rules and scale"),
)


def monolithic_section(summary: dict, trees: dict[str, Tree]) -> list[str]:
    """The monolithic baselines beside the hierarchy they were meant to lose to, with the budgets of both."""
    md = []
    for mono, hier, rules in MONOLITHIC_PAIRS:
        if mono not in summary or hier not in summary:
            continue
        m, h = summary[mono], summary[hier]
        md.append(f"\n## Monolithic against hierarchical: {mono} and {hier} ({rules})\n")
        md.append("| controller | left the room | found the teammate | whole task | paper, whole task |")
        md.append("|---|---|---|---|---|")
        for name, part, paper in ((mono, m, PAPER_WHOLE_TASK[mono]), (hier, h, "94 % (best run)")):
            if "completed" in part:
                md.append(f"| {name} | {pct(part['left_room'])} | {pct(part['found_teammate'])} | "
                          f"{pct(part['completed'])} | {paper} |")  # fmt: skip
            else:
                md.append(f"| {name} | still being evolved | | | {paper} |")
            if "mean_of_runs" in part:  # what the paper's monolithic figures are: each run's best controller
                left, found, done = part["mean_of_runs"]
                md.append(f"| {name}, mean of its runs | {pct(left)} | {pct(found)} | {pct(done)} | {paper} |")
        bm, bh = budget(trees[mono]), budget(trees[hier])
        md.append(f"\nEvolution budget in simulated control cycles at most (runs × generations × genomes × samples "
                  f"× cycles per sample, summed over evolved nodes): {mono} {bm:.3g}, {hier} {bh:.3g} "
                  f"(the monolithic baseline had {bm / bh:.2f}× the hierarchy's).")  # fmt: skip
    return md


def comparison_section(path: Path, images: Path) -> list[str]:
    """The node algorithms side by side, as tools/compare_algorithms.py measured them (docs/comparison.json)."""
    if not path.exists():
        return []
    data = json.loads(path.read_text())
    md = ["\n## Node algorithms side by side\n",
          "Measured by `python tools/compare_algorithms.py` (regenerate with it, then this script): the same node, "
          "network, task and budget for each algorithm; each run's best genome (last generation) scored on fresh "
          "post-evaluation samples.\n"]  # fmt: skip
    for name, r in data.items():
        b = r["budget"]
        md.append(f"### {name}: `{r['node']}` of `{r['tree']}`\n")
        md.append(f"{b['runs']} runs × {b['generations']} generations × {b['population']} genomes × {b['samples']} "
                  f"samples × at most {b['steps']} cycles; {b['posteval_per_config']} fresh samples per "
                  "configuration.\n")  # fmt: skip
        md.append("| algorithm | fresh solve rate, mean ± sd of runs | best run | control cycles simulated | "
                  "evolution wall time |")  # fmt: skip
        md.append("|---|---|---|---|---|")
        for alg, a in r["algorithms"].items():
            md.append(f"| {alg} | {pct(a['fresh_mean'])} ± {100 * a['fresh_sd']:.1f} | {pct(a['fresh_best'])} | "
                      f"{a['control_cycles']:.3g} | {a['seconds'] / 60:.1f} min |")  # fmt: skip
        md.append(f"\n![fitness per generation]({images.name}/comparison-{name}-fitness.png)\n")
        md.append(f"![fresh solve rates]({images.name}/comparison-{name}-solve-rates.png)\n")
    return md


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", choices=sorted(SCALES), default="shipped")
    ap.add_argument("--experiments", default=",".join(EXPERIMENTS))
    ap.add_argument("--report", type=Path, default=ROOT / "docs" / "reproduction.md")
    ap.add_argument("--images", type=Path, default=ROOT / "docs" / "img")
    ap.add_argument("--work", type=Path, default=ROOT / "runs", help="results of scales other than shipped")
    ap.add_argument("--comparison", type=Path, default=ROOT / "docs" / "comparison.json",
                    help="tools/compare_algorithms.py's results, reported if the file exists")  # fmt: skip
    ap.add_argument("--no-evolve", action="store_true", help="report on the results there are; evolve nothing")
    args = ap.parse_args()
    args.images.mkdir(parents=True, exist_ok=True)
    names = [n for n in args.experiments.split(",") if n]
    trees = {n: scaled(load_tree(ROOT / "examples" / n / "tree.yaml"), args.scale, args.work) for n in names}
    if args.scale != "shipped":
        # a reused node (the cleaning trees' Turn Right, Fig. 8's Clean) comes from its tree evolved at the same
        # scale when that tree is reproduced too (EXPERIMENTS lists it before the trees that reuse it)
        by_path = {(ROOT / "examples" / n / "tree.yaml").resolve(): t for n, t in trees.items()}
        for tree in trees.values():
            for node, (other, target) in tree.references.items():
                if other.path.resolve() in by_path:
                    tree.references[node] = (by_path[other.path.resolve()], target)
                    # a run named in the shipped tree was chosen among the shipped runs: here, the selected one
                    tree.nodes[node] = tree.nodes[node].model_copy(update={"run": None})
    measured = {}
    for n, tree in trees.items():
        if not args.no_evolve:
            t0 = time.perf_counter()
            evolved = evolve_tree(tree, announce=lambda node, msg, n=n: print(f"{n}/{node}: {msg}", flush=True))
            measured[n] = (evolved, time.perf_counter() - t0)
    md = [
        "# Reproduction of the paper's experiments",
        "",
        "Generated by `python tools/reproduce.py"
        + ("" if args.scale == "shipped" else f" --scale {args.scale}")
        + "` — do not edit by hand.",
        "",
        f"Scale: **{args.scale}** ("
        + ("each tree's own settings, shown per node below" if args.scale == "shipped" else str(SCALES[args.scale]))
        + "). The paper's scale is 10 runs × 100 genomes × 50 samples per node and 100 post-evaluation samples "
        "per environment configuration (paper §4).",
        "",
        f"Machine: {platform.machine()}, {platform.system()}, {__import__('os').cpu_count()} cores, "
        f"Python {platform.python_version()}. Solve rates are over the post-evaluation samples of each node's "
        "own task (every configuration: light combinations, arms, dust rates); a node's selected run is the "
        'best by solve rate (cleaning: by fitness). "Best on fresh samples" scores that run again on as many '
        "samples drawn from another seed, which selection never saw: the figure to set beside the paper's; the "
        "root's break-down and trajectories are on fresh samples too.",
    ]
    summary: dict = {}
    intro = len(md)
    for n, tree in trees.items():
        summary[n] = report_experiment(n, tree, args.images, md)
        if n in measured:
            evolved, secs = measured[n]
            md.append(f"This invocation evolved {len(evolved)} node(s) of {n} in {secs / 60:.1f} min"
                      + (f" ({', '.join(evolved)})." if evolved else " (all cached)."))  # fmt: skip
    md.extend(monolithic_section(summary, trees))
    md.extend(comparison_section(args.comparison, args.images))
    figures, summary["figures"] = figures_section(summary)
    md[intro:intro] = figures
    args.report.parent.mkdir(parents=True, exist_ok=True)
    args.report.write_text("\n".join(md) + "\n")
    (args.report.with_suffix(".json")).write_text(json.dumps(summary, indent=1, default=float) + "\n")
    print(f"wrote {args.report} and {args.images}/")


if __name__ == "__main__":
    main()
