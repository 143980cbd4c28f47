"""Pictures of runs and results: arenas with trajectories, fitness trajectories (Fig. 5), box plots (Fig. 9);
for the reproduction report and `hevo plot`.  matplotlib (the `plot` extra) with the Agg backend, PNG files."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from hevo.sim.world import SampleBatch  # noqa: E402


def _grid(n: int, w: float, h: float, cols: int = 3):
    """A figure of n panels in rows of at most `cols`, each w x h inches (never one long strip)."""
    cols = max(1, min(cols, n))
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(w * cols, h * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:n])


def arena(batch: SampleBatch, poses: np.ndarray, samples: list[int], path: Path, title: str) -> None:
    """Each sample's walls (grey), lights (yellow), teammate (green) and the robot's path (coloured by time)."""
    from matplotlib.lines import Line2D

    n = len(samples)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n + 0.8, 3.8), squeeze=False)
    dots = None
    for ax, e in zip(axes[0], samples, strict=True):
        s = e
        r0, r1 = batch.rect_start[s], batch.rect_start[s + 1]
        for (x0, y0, x1, y1), door in zip(batch.rects[r0:r1], batch.rect_door[r0:r1], strict=True):
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="tab:orange" if door else "0.35", lw=0))
        bt = batch.buttons[s][~np.isnan(batch.buttons[s, :, 0])]
        if len(bt):
            ax.plot(*bt.T, "X", color="tab:red", ms=6)
        l0, l1 = batch.light_start[s], batch.light_start[s + 1]
        if l1 > l0:
            ax.plot(*batch.lights[l0:l1].T, "o", color="gold", ms=5)
        if not np.isnan(batch.teammate[s, 0]):
            ax.plot(*batch.teammate[s], "s", color="tab:green", ms=5)
        p = poses[e]
        ok = ~np.isnan(p[:, 0])
        dots = ax.scatter(p[ok, 0], p[ok, 1], c=np.arange(ok.sum()), cmap="viridis", s=1.5, lw=0)
        ax.plot(*batch.start[s, :2], "o", color="tab:red", ms=4)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"sample {s} (config {batch.cfg[s]})", fontsize=8)
    fig.suptitle(title, fontsize=10)
    key = [Line2D([], [], marker=m, color=c, ls="", ms=5, label=lab) for m, c, lab in
           (("o", "tab:red", "start"), ("o", "gold", "light"), ("s", "tab:green", "teammate"),
            ("X", "tab:red", "button"))]  # fmt: skip
    fig.legend(handles=key, loc="lower center", ncol=4, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    if dots is not None:
        fig.colorbar(dots, ax=list(axes[0]), fraction=0.03, pad=0.02).set_label("control cycle", fontsize=7)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fitness_trajectories(histories: dict[str, dict], path: Path) -> None:
    """Per node: the best fitness per generation of every run (thin) and their mean (thick), like Fig. 5."""
    fig, axes = _grid(len(histories), 3.6, 2.9)
    for ax, (name, h) in zip(axes, histories.items(), strict=True):
        best = [np.asarray(b) for b in h["best"]]
        for b in best:
            ax.plot(b, lw=0.6, color="0.6")
        m = min(len(b) for b in best)
        ax.plot(np.mean([b[:m] for b in best], axis=0), lw=1.8, color="tab:blue", label="mean of runs")
        top = int(np.argmax([b[-1] for b in best]))
        ax.plot(best[top], lw=1.2, color="tab:red", label="best run")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("generation")
        ax.set_ylabel("fitness")
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def boxplot(groups: dict[str, np.ndarray], path: Path, ylabel: str, title: str) -> None:
    fig, ax = plt.subplots(figsize=(1.2 + 1.1 * len(groups), 3.0))
    ax.boxplot(list(groups.values()), tick_labels=list(groups.keys()))
    if max((len(k) for k in groups), default=0) > 6:  # long node names: slanted, not overlapping
        plt.setp(ax.get_xticklabels(), rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
