"""How far a node's post-evaluation figures could move on fresh samples, and whether a paper's figure is apart.

A run's solve rate is a count over its post-evaluation samples, so "the best run" and "runs above 89 %" are
one draw each.  This prints each run's 95 % (Wilson) interval, a two-sided test of the best run against a
figure read on as many samples (`--paper-best`), and, by Monte Carlo, how often a fresh post-evaluation of the
same runs (each run's rate drawn from its Beta posterior, then a new count on as many samples) would put the
best at or above `--paper-best` and at least `--paper-runs` runs above `--above`.

    python tools/spread.py [TREE] [--node rescue] [--paper-best 0.94] [--paper-runs 7] [--above 0.89]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from hevo.pipeline import read_result
from hevo.tree import load_tree


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of k successes in n trials."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def two_proportion_p(k1: int, k2: int, n: int) -> float:
    """Two-sided p-value of the pooled z-test that k1/n and k2/n come from one rate."""
    pooled = (k1 + k2) / (2 * n)
    if pooled in (0.0, 1.0):
        return 1.0
    z = (k1 - k2) / n / math.sqrt(pooled * (1 - pooled) * 2 / n)
    return math.erfc(abs(z) / math.sqrt(2))


def redraw(
    counts: np.ndarray, n: int, best: float, runs: int, above: float, draws: int, seed: int = 0
) -> tuple[float, float]:
    """P(best >= `best`) and P(at least `runs` runs > `above`) on a fresh post-evaluation of n samples a run."""
    rng = np.random.default_rng(seed)
    rates = rng.beta(counts + 1, n - counts + 1, size=(draws, counts.size))
    fresh = rng.binomial(n, rates) / n
    return float((fresh.max(axis=1) >= best - 1e-12).mean()), float(((fresh > above).sum(axis=1) >= runs).mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tree", nargs="?", default=Path("examples/rescue/tree.yaml"), type=Path)
    ap.add_argument("--node", help="an evolved node with a result (default: the tree's root)")
    ap.add_argument("--paper-best", type=float, default=0.94, help="the paper's best run (default: 0.94)")
    ap.add_argument("--paper-runs", type=int, default=7, help="the paper's runs above --above (default: 7)")
    ap.add_argument("--above", type=float, default=0.89, help="(default: 0.89)")
    ap.add_argument("--draws", type=int, default=100_000)
    args = ap.parse_args()
    tree = load_tree(args.tree)
    node = args.node or tree.root
    result = read_result(tree, node) if node in tree.nodes else None
    if result is None:
        ap.error(f"--node {node}: not an evolved node with a result in {args.tree}")
    pe = result["posteval"]
    n = pe["samples_per_config"] * pe["configs"]
    counts = np.array([round(r["solve_rate"] * n) for r in pe["runs"]])
    print(f"{args.tree}: {node}, {counts.size} runs, {n} post-evaluation samples each")
    print("  run  solved   95 % interval")
    for r, k in zip(pe["runs"], counts, strict=True):
        lo, hi = wilson(int(k), n)
        print(f"  {r['run']:3d}  {k / n:6.1%}   {lo:6.1%} – {hi:6.1%}")
    b = int(counts.argmax())
    k_paper = round(args.paper_best * n)
    p = two_proportion_p(int(counts[b]), k_paper, n)
    best = f"best {counts[b] / n:.1%} (run {pe['runs'][b]['run']})"
    print(f"{best}, against {k_paper / n:.1%} on as many samples: p = {p:.2f}")
    p_best, p_runs = redraw(counts, n, k_paper / n, args.paper_runs, args.above, args.draws)
    print(
        f"in {args.draws} fresh post-evaluations of these runs: best >= {k_paper / n:.1%} in {p_best:.0%}, "
        f">= {args.paper_runs} runs > {args.above:.0%} in {p_runs:.0%}"
    )


if __name__ == "__main__":
    main()
