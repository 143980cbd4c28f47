"""Reading back an off-board log (docs/offboard.md): a summary, a replay and a plot.

The replay steps the trained tree again on the inputs the log recorded and checks, cycle by cycle, that it
chooses the same primitive and sends the same wheel speeds: what ran on the robot is what the tree does, and a
log from a different or re-evolved tree is caught.  Every input the runner produces is a multiple of 1/4096
(the on-board integer conversion) or 0/1, so the 5-decimal inputs of the log are restored exactly.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hevo.config import ConfigError
from hevo.controller.fixed import ONE, steps_per_s
from hevo.controller.program import Controller, Program
from hevo.sim.world import SENSORS

ONE_CYCLE = "one cycle of `hevo offboard --log` per line"
KEYS = ("cycle", "t", "prox", "ambient", "inputs", "active", "speeds", "overrun")


def load_log(path: Path) -> list[dict]:
    """The cycles of a `hevo offboard --log` file; a line that is not one names the file and line."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the log ({exc.strerror})") from None
    rows = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"{path}:{n}: not JSON ({exc.msg}); expected {ONE_CYCLE}") from None
        missing = [k for k in KEYS if not isinstance(row, dict) or k not in row]
        if missing:
            raise ConfigError(f"{path}:{n}: missing {', '.join(missing)}; expected {ONE_CYCLE}")
        rows.append(row)
    if not rows:
        raise ConfigError(f"{path}: no cycles in the log")
    return rows


@dataclass
class Summary:
    cycles: int
    seconds: float
    period_ms_mean: float
    period_ms_p99_jitter: float
    overruns: int
    active_share: dict[str, float] = field(default_factory=dict)  # fraction of cycles per primitive path


def summarise(rows: list[dict], period_s: float = 0.1) -> Summary:
    t = np.array([r["t"] for r in rows], dtype=float)
    periods = np.diff(t) * 1000
    paths = [r["active"] for r in rows]
    share = {p: paths.count(p) / len(paths) for p in dict.fromkeys(paths)}
    return Summary(
        cycles=len(rows),
        seconds=round(float(t[-1] - t[0]), 3),
        period_ms_mean=round(float(periods.mean()), 3) if len(periods) else 0.0,
        period_ms_p99_jitter=round(float(np.percentile(np.abs(periods - period_s * 1000), 99)), 3)
        if len(periods)
        else 0.0,
        overruns=int(sum(bool(r["overrun"]) for r in rows[1:])),
        active_share=share,
    )


@dataclass
class Replay:
    cycles: int
    matching: int  # cycles whose active path and speeds are both the logged ones
    first_mismatch: dict | None  # {cycle, logged: {active, speeds}, replayed: {...}}


def replay(program: Program, rows: list[dict], jbot_compat: bool = True) -> Replay:
    ctrl = Controller(program, jbot_compat=jbot_compat)
    matching, first = 0, None
    for r in rows:
        x = np.round(np.asarray(r["inputs"], dtype=float) * ONE) / ONE
        if x.shape != (len(SENSORS),):
            n = len(SENSORS)
            raise ConfigError(f"cycle {r['cycle']}: {x.size} inputs logged, expected one per hevo sensor ({n})")
        wheels, path = ctrl.step(x)
        speeds = [steps_per_s(round(wheels[0] * ONE)), steps_per_s(round(wheels[1] * ONE))]
        if path == r["active"] and speeds == list(r["speeds"]):
            matching += 1
        elif first is None:
            first = {"cycle": r["cycle"], "logged": {"active": r["active"], "speeds": list(r["speeds"])},
                     "replayed": {"active": path, "speeds": speeds}}  # fmt: skip
    return Replay(len(rows), matching, first)


def plot(rows: list[dict], out: Path, title: str = "") -> None:
    """Inputs, wheel speeds, the active primitive and the cycle period against time, in one PNG."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ConfigError("plotting needs matplotlib: pip install 'hevo[plot]'") from None

    t = np.array([r["t"] for r in rows], dtype=float)
    x = np.array([r["inputs"] for r in rows], dtype=float)
    speeds = np.array([r["speeds"] for r in rows], dtype=float)
    paths = list(dict.fromkeys(r["active"] for r in rows))
    fig, ax = plt.subplots(4, 1, figsize=(10, 9), sharex=True, height_ratios=[3, 2, 1.5, 1.5])
    for k in range(x.shape[1]):
        if np.any(x[:, k]):
            ax[0].plot(t, x[:, k], lw=1, label=SENSORS[k])
    ax[0].set_ylabel("network input")
    ax[0].legend(fontsize=7, ncol=4, loc="upper right")
    ax[1].plot(t, speeds[:, 0], lw=1, label="left")
    ax[1].plot(t, speeds[:, 1], lw=1, label="right")
    ax[1].set_ylabel("wheel (steps/s)")
    ax[1].legend(fontsize=7, loc="upper right")
    ax[2].step(t, [paths.index(r["active"]) for r in rows], where="post", lw=1)
    ax[2].set_yticks(range(len(paths)), [p.split("/", 1)[-1] or p for p in paths], fontsize=7)
    ax[2].set_ylabel("active")
    ax[3].plot(t[1:], np.diff(t) * 1000, lw=1)
    ax[3].set_ylabel("period (ms)")
    ax[3].set_xlabel("time (s)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
