"""Real-robot sensor tables (REFERENCE.md §2) and the interpolation both directions of the IR model use.

The IR model converts a ray's hit distance to a raw ADC value with one measured sensor's row (plus that
row's noise), then back to a network input through the *average* row.  The same inverse conversion is what
the robot has to compute from its calibrated readings, so it lives here once.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

import numba as nb
import numpy as np

from hevo.sim.jitopts import FASTMATH

IR_MAX_CM = 12.0  # the table's last distance; input = 1 - d'/12
IR_FLOOR_RAW = 9.405  # raw value at 12 cm in the avg row: at or below it the input is 0


@dataclass(frozen=True)
class IRTable:
    """Measured IR samples: distances (cm), the avg row, per-sensor reference rows and their std rows."""

    distances_cm: np.ndarray  # (K,)
    avg: np.ndarray  # (K,)
    ref: np.ndarray  # (R, K)
    std: np.ndarray  # (R, K)
    names: tuple[str, ...]  # "robot/sensor" of each reference row


def load_ir_table(path: str | Path | None = None) -> IRTable:
    """Read a table in the format of `epuck_ir_samples.csv` (documented in docs/sensor-tables.md)."""
    if path is None:
        text = resources.files("hevo.data").joinpath("epuck_ir_samples.csv").read_text()
    else:
        text = Path(path).read_text()
    rows = [r for r in csv.reader(line for line in text.splitlines() if not line.startswith("#"))]
    header, body = rows[0], [r for r in rows[1:] if r]
    dist = np.array([float(h[1:]) for h in header[3:]])
    avg = None
    ref: dict[tuple[str, str], np.ndarray] = {}
    std: dict[tuple[str, str], np.ndarray] = {}
    for kind, robot, sensor, *vals in body:
        v = np.array([float(x) for x in vals])
        if kind == "avg":
            avg = v
        elif kind == "ref":
            ref[(robot, sensor)] = v
        elif kind == "std":
            std[(robot, sensor)] = v
    if avg is None or not ref or set(ref) != set(std):
        raise ValueError(f"{path}: needs one avg row and matching ref/std rows")
    keys = sorted(ref)
    return IRTable(
        distances_cm=dist,
        avg=avg,
        ref=np.stack([ref[k] for k in keys]),
        std=np.stack([std[k] for k in keys]),
        names=tuple(f"{r}/{s}" for r, s in keys),
    )


@cache
def default_ir_table() -> IRTable:
    return load_ir_table()


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def ir_raw(dist: np.ndarray, ref: np.ndarray, std: np.ndarray, d: float, z: float) -> float:
    """Raw value at distance `d` of one reference row plus `z * floor(std)` (z a standard normal draw).

    One table search serves both rows; the caller passes z = 0 for a noiseless reading.
    """
    n = dist.shape[0]
    if d <= dist[0]:
        return ref[0] + z * np.floor(std[0])
    if d >= dist[n - 1]:
        return ref[n - 1] + z * np.floor(std[n - 1])
    i = 1
    while dist[i] < d:
        i += 1
    f = (d - dist[i - 1]) / (dist[i] - dist[i - 1])
    sd = std[i - 1] + f * (std[i] - std[i - 1])
    return ref[i - 1] + f * (ref[i] - ref[i - 1]) + z * np.floor(sd)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def raw_to_input(dist: np.ndarray, avg: np.ndarray, raw: float) -> float:
    """Network input from a raw IR value: inverse interpolation in the avg row, then 1 - d'/12.

    The avg row is not monotone at its far end (8.75 at 11 cm, 9.405 at 12 cm); the first segment from 0 cm
    that brackets `raw` is used, as JBotEvolver did.
    """
    if raw <= IR_FLOOR_RAW:
        return 0.0
    if raw >= avg[0]:
        return 1.0
    n = dist.shape[0]
    for i in range(1, n):
        hi = avg[i - 1]
        lo = avg[i]
        if lo <= raw <= hi:
            f = (hi - raw) / (hi - lo) if hi > lo else 0.0
            d = dist[i - 1] + f * (dist[i] - dist[i - 1])
            v = 1.0 - d / IR_MAX_CM
            return v if v > 0.0 else 0.0
    return 0.0
