"""Where a trained tree's root (or any evolved node) fails its task, and when its arbitrator hands each phase
to a valid child.

The node's post-evaluation samples (the ones its solve rate is measured on) are stepped once with recording.
Per environment configuration (light combination, arm, maze) the solve rate and how the other samples ended;
for an arbitrator, the share of cycles each child held control, overall and per configuration.  Every unsolved
sample is grouped by the phase it ended in, how it ended and the maze cell it ended in (a
wrong-way ending stops on entering the first wrong cell, so the cell names the junction that was failed).  For
a root evolved with the derived fitness, each phase entered then gets its handoff: the cycle, relative to the
phase's first cycle, at which a child valid in that phase first held control (negative: chosen before the
robot entered the phase), solved and failed samples apart, and how many samples chose an invalid child after
it (choosing the valid one again resets it), then how many of those failed in that phase against the other
samples, each such failure with how long and how often the valid child was let go, and where first.  A child
handed the robot far from where its own task starts it, or reset on the way, is how a whole task fails more
often than its children do.  Last, the share of each phase's cycles that each child held control, beside the
phase's term of the derived fitness: a run stuck on a plateau of that fitness shows here which phase it gives
to which child.

    python tools/failures.py [TREE]             # the root's selected result (trained/)
    python tools/failures.py TREE --run N       # run N's best genome as last checkpointed (runs/), any run
    python tools/failures.py TREE --node NAME   # another evolved node of the tree, with its subtree
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from hevo.config import ConfigError, NodeConfig
from hevo.evaluate import Subject, evaluate, posteval_samples
from hevo.evolve import load_run
from hevo.pipeline import Resolver
from hevo.sim.outcomes import Outcomes
from hevo.sim.world import COLLIDED, REACHED_GOAL, TIME_EXPIRED, WRONG_WAY
from hevo.tree import load_tree

ENDINGS = {TIME_EXPIRED: "out of time", REACHED_GOAL: "goal", COLLIDED: "collision", WRONG_WAY: "wrong way"}


def handoff(chosen: np.ndarray, valid: set[int], t0: int, t_end: int) -> int | None:
    """Cycle (relative to t0) from which a valid child held control through t0 or first took it after t0;
    None if no valid child held control in [t0, t_end)."""
    if t0 >= t_end:
        return None
    if chosen[t0] in valid:
        t = t0
        while t > 0 and chosen[t - 1] == chosen[t0]:
            t -= 1
        return t - t0
    later = np.flatnonzero(np.isin(chosen[t0:t_end], list(valid)))
    return int(later[0]) if later.size else None


def quartiles(x: list[int]) -> str:
    if not x:
        return "-"
    q = np.percentile(x, [25, 50, 75])
    return f"{q[1]:+.0f} ({q[0]:+.0f} .. {q[2]:+.0f})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tree", nargs="?", default=Path("examples/rescue/tree.yaml"), type=Path)
    ap.add_argument("--run", type=int, help="analyse this run's checkpointed best genome, not the selected result")
    ap.add_argument("--node", help="an evolved node of the tree (default: its root)")
    args = ap.parse_args()
    try:
        report(args.tree, args.run, args.node)
    except ConfigError as exc:
        sys.exit(f"error: {exc}")


def subject_and_genome(tree_path: Path, run: int | None, node: str | None = None) -> tuple[Subject, np.ndarray, str]:
    """The node (default: the root) as a subject and the genome to step: the selected result's (already in the
    program), or run `run`'s best of its last checkpointed generation."""
    tree = load_tree(tree_path)
    res = Resolver(tree)
    name = node or tree.root
    spec = tree.nodes.get(name)
    if not isinstance(spec, NodeConfig):
        evolved = ", ".join(n for n, s in tree.nodes.items() if isinstance(s, NodeConfig))
        raise ConfigError(f"{tree_path}: {name!r} is not an evolved node of the tree; expected one of: {evolved}")
    if run is None:
        return Subject(spec, spec.make_task(), res.program(name)), np.zeros((1, 0)), "selected result"
    work = res.work_dir(name)
    state = load_run(work, run)
    if state is None:
        raise ConfigError(f"{tree_path}: run {run} of {name!r} has no checkpoint in {work}; evolve it first")
    return res.subject(name), state.best_genome[None], f"run {run}, generation {state.generation}"


def by_configuration(subject: Subject, cfg: np.ndarray, out: Outcomes, solved: np.ndarray, leaves: np.ndarray) -> None:
    """Per environment configuration: solved, how the rest ended, and for an arbitrator each child's share."""
    prog = subject.program
    kids = list(prog.active_shares(leaves))
    print("\nBy configuration: solved, how the other samples ended" + (", each child's share of the cycles" if kids
                                                                          else ""))  # fmt: skip
    ended = (TIME_EXPIRED, COLLIDED, WRONG_WAY)
    print(f"  {'config':>6} {'samples':>7} {'solved':>7} " + "".join(f"{ENDINGS[s]:>12}" for s in ended)
          + "".join(f"{k:>16}" for k in kids))  # fmt: skip
    rows = [(None, np.ones(len(cfg), bool))] + [(c, cfg == c) for c in np.unique(cfg)]
    for c, m in rows:
        ends = [int(((out.status == s) & m).sum()) for s in ended]
        shares = prog.active_shares(leaves[m]) if kids else {}
        label = "all" if c is None else str(int(c))
        print(f"  {label:>6} {int(m.sum()):7d} {solved[m].mean():7.1%} " + "".join(f"{v:12d}" for v in ends)
              + "".join(f"{shares.get(k, 0.0):16.1%}" for k in kids))  # fmt: skip


def report(tree_path: Path, run: int | None, node: str | None = None) -> None:
    subject, genome, what = subject_and_genome(tree_path, run, node)
    spec, task = subject.config, subject.task
    batch = posteval_samples(subject, spec.posteval.samples)
    ev = evaluate(subject, genome, batch, record=batch.size)
    out, solved = ev.outcomes, ev.solved[0]
    phases = task.phases or ("task",)
    print(
        f"{tree_path}: {spec.name} ({what}), {batch.size} post-evaluation samples, {solved.mean():.1%} solved, "
        f"fitness {ev.fitness.mean():.3f}"
    )

    by_configuration(subject, batch.cfg, out, solved, ev.recording.leaves)
    poses = ev.recording.poses
    last = np.maximum(out.steps - 1, 0)
    end_xy = poses[np.arange(batch.size), last, :2]
    cell = np.rint(end_xy / batch.cell[:, None]).astype(int)
    fails = Counter(
        (phases[out.phase[e]], ENDINGS[int(out.status[e])], tuple(int(v) for v in cell[e]))
        for e in np.flatnonzero(~solved)
    )
    print(f"\n{int((~solved).sum())} failures, by the phase each ended in, how, and its last maze cell:")
    for (ph, how, c), n in sorted(fails.items(), key=lambda kv: -kv[1]):
        print(f"  {n:4d}  {ph:<8} {how:<12} cell {c}")

    if not spec.valid:
        return
    chosen = subject.program.root_child(ev.recording.leaves)
    starts = np.concatenate([np.zeros((batch.size, 1), int), np.cumsum(out.phase_steps, axis=1)], axis=1)
    print("\nHandoff: cycles from a phase's first cycle to when a valid child first held control (negative: chosen")
    print("before the robot entered the phase), median (quartiles) over the samples that entered the phase; then")
    print("how many samples never chose a valid child in it, and how many chose an invalid one after the handoff")
    print(f"  {'phase':<8} {'valid':<18} {'solved':>22} {'failed':>22}  never  invalid after (solved / failed)")
    let_go: dict[int, dict[int, np.ndarray]] = {}  # phase -> sample -> its cycles after the handoff, no valid child
    for p, ph in enumerate(phases):
        kids = {spec.children.index(k) for k in spec.valid.get(ph, [])}
        lags: dict[int, int | None] = {}
        let_go[p] = {}
        for e in np.flatnonzero(out.phase >= p):
            t0, t1 = int(starts[e, p]), int(starts[e, p + 1])
            lags[e] = lag = handoff(chosen[e], kids, t0, t1)
            if lag is None:
                continue
            t_h = t0 + max(lag, 0)
            away = t_h + np.flatnonzero(~np.isin(chosen[e, t_h:t1], list(kids)))
            if away.size:
                let_go[p][e] = away
        after = Counter(bool(solved[e]) for e in let_go[p])
        ok = [v for e, v in lags.items() if v is not None and solved[e]]
        bad = [v for e, v in lags.items() if v is not None and not solved[e]]
        never = sum(v is None for v in lags.values())
        names = ", ".join(spec.valid.get(ph, []))
        print(
            f"  {ph:<8} {names:<18} {quartiles(ok):>22} {quartiles(bad):>22}  {never:5d}  "
            f"{after[True]} / {after[False]}"
        )
    let_go_report(let_go, out, solved, phases, poses, batch.cell)
    choices(chosen, starts, out, spec.children, phases)


def let_go_report(
    let_go: dict[int, dict[int, np.ndarray]],
    out: Outcomes,
    solved: np.ndarray,
    phases: tuple[str, ...],
    poses: np.ndarray,
    cell_size: np.ndarray,
) -> None:
    """How often a phase fails after its valid child was let go (and, chosen again, reset), against the other
    samples that entered it; then each such failure: how long and how often it was let go, and where first."""
    print("\nLet go: of the samples whose arbitrator took a phase from its valid child after the handoff, how many")
    print("failed in that phase, against the other samples that entered it; then each of those failures: the")
    print("cycles without a valid child, how many times it was let go, and where it was first (in maze cells)")
    print(f"  {'phase':<8} {'let go: failed there':>22} {'others: failed there':>22}")
    ended_in = {p: (~solved) & (out.phase == p) for p in let_go}
    for p, samples in let_go.items():
        entered = np.flatnonzero(out.phase >= p)
        mine = np.array(sorted(samples), dtype=int)
        others = np.setdiff1d(entered, mine)
        n_mine, n_others = int(ended_in[p][mine].sum()), int(ended_in[p][others].sum())
        print(f"  {phases[p]:<8} {f'{n_mine} of {mine.size}':>22} {f'{n_others} of {others.size}':>22}")
    print(f"  {'sample':>6}  {'phase':<8} {'cycles':>6} {'times':>6}  first let go at")
    for p, samples in let_go.items():
        for e, away in sorted(samples.items()):
            if not ended_in[p][e]:
                continue
            times = 1 + int((np.diff(away) > 1).sum())
            x, y = poses[e, away[0], :2] / cell_size[e]
            print(f"  {f'#{e}':>6}  {phases[p]:<8} {away.size:6d} {times:6d}  ({x:+.1f}, {y:+.1f})")


def choices(
    chosen: np.ndarray, starts: np.ndarray, out: Outcomes, children: list[str], phases: tuple[str, ...]
) -> None:
    """Per phase, the share of its cycles each child held control, and its mean derived-fitness term."""
    print("\nChoices: the share of each phase's cycles that each child held control (all samples), and the phase's")
    print("term (t_s - w_s) / T_s of the derived fitness, mean over the samples that entered it")
    width = max(len(c) for c in children) + 2
    print(f"  {'phase':<8} " + "".join(f"{c:>{width}}" for c in children) + f"{'term':>8}")
    for p, ph in enumerate(phases):
        held = np.zeros(len(children))
        for e in range(chosen.shape[0]):
            c = chosen[e, int(starts[e, p]) : int(starts[e, p + 1])]
            held += np.bincount(c[c >= 0], minlength=len(children))[: len(children)]
        steps = out.phase_steps[:, p].astype(np.float64)
        entered = steps > 0
        if not entered.any():
            print(f"  {ph:<8} " + "".join(f"{'-':>{width}}" for _ in children) + f"{'-':>8}")
            continue
        term = (out.phase_valid[entered, p] - out.phase_invalid[entered, p]) / steps[entered]
        shares = held / max(held.sum(), 1)
        print(f"  {ph:<8} " + "".join(f"{v:>{width - 1}.1%} " for v in shares) + f"{term.mean():>+8.2f}")


if __name__ == "__main__":
    main()
