"""Where a trained turn primitive can be chosen: its solve rate by how far before the junction it starts.

A behaviour arbitrator can choose "Turn Left" or "Turn Right" only once its lateral IR senses the opening, and
choosing a turn resets it there, so a turn that works only from far back fails under its parent however well
the parent arbitrates.  For each turn node of a tree this runs the trained primitive on its own task, on the
side-opening paths (a turn beside a straight way on, the shape of every junction on Return to Room's way
back) and on the rest of the node's mazes, with the start moved to each band of distances before the turn's
cell centre (`turn_approach`), and prints the solve rates.

    python tools/turn_window.py [TREE] [--nodes turn-left turn-right] [--samples 100]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hevo.pipeline import Resolver  # noqa: E402
from hevo.tree import load_tree  # noqa: E402
from tools.handed import solve_rate  # noqa: E402

SIDE_OPENINGS = ["inverse0:0", "inverse2:0"]
BANDS = [(-0.05, 0.0), (0.0, 0.05), (0.05, 0.1), (0.1, 0.15), (0.15, 0.25)]


def band_rate(res: Resolver, node: str, mazes: list[str], band: tuple[float, float], samples: int) -> float:
    opts = {**res.tree.nodes[node].task_options, "mazes": mazes, "turn_approach": list(band),
            "side_turn_approach": list(band)}  # fmt: skip
    return solve_rate(res, node, res.tree.nodes[node].task, opts, samples)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tree", nargs="?", default=Path("examples/rescue/tree.yaml"), type=Path)
    ap.add_argument("--nodes", nargs="+", default=["turn-left", "turn-right"])
    ap.add_argument("--samples", type=int, default=100, help="samples per maze path and band")
    args = ap.parse_args()
    res = Resolver(load_tree(args.tree))
    print(f"{args.tree}: solve rate by start distance before the turn's cell centre (m)")
    print(f"{'node':<12} {'paths':<15} " + " ".join(f"{f'{lo:+.2f}..{hi:+.2f}':>12}" for lo, hi in BANDS))
    for node in args.nodes:
        own = res.tree.nodes[node].make_task().opts.mazes
        groups = {"side openings": SIDE_OPENINGS, "the others": [m for m in own if m not in SIDE_OPENINGS]}
        for label, mazes in groups.items():
            rates = [band_rate(res, node, mazes, band, args.samples) for band in BANDS]
            print(f"{node:<12} {label:<15} " + " ".join(f"{r:>12.1%}" for r in rates))


if __name__ == "__main__":
    main()
