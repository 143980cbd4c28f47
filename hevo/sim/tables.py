"""Real-robot sensor tables (docs/simulator.md) and the interpolation both directions of the IR model use.

The IR model converts a ray's hit distance to a raw ADC value with one measured sensor's row (plus that
row's noise), then back to a network input through the *average* row.  The same inverse conversion is what
the robot has to compute from its calibrated readings, so it lives here once.

The compiled conversions read each table segment's slope, stored with the table (`IRTable.row_coef`,
`avg_coef`), so an interpolation is a multiply-add: the divisions it replaced were about a tenth of the IR
step (docs/simulator.md, "Speed"), and the inverse has the form of the robot's Q12 one (hevo.controller.robot_io).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path

import numba as nb
import numpy as np

from hevo.files import NotText, read_input_text
from hevo.sim.jitopts import FASTMATH


@dataclass(frozen=True)
class IRTable:
    """Measured IR samples: distances (cm), the avg row, per-sensor reference rows and their std rows."""

    distances_cm: np.ndarray  # (K,)
    avg: np.ndarray  # (K,)
    ref: np.ndarray  # (R, K)
    std: np.ndarray  # (R, K)
    names: tuple[str, ...]  # "robot/sensor" of each reference row
    # derived, what the compiled conversions read; entry i of a slope row is the segment from i - 1 to i
    row_coef: np.ndarray = field(init=False, repr=False, compare=False)  # (R, 4, K): ref, its slope, std, its slope
    avg_coef: np.ndarray = field(init=False, repr=False, compare=False)  # (3, K): avg, 1 - d[i-1]/D, dinput/draw

    def __post_init__(self) -> None:
        d, a = self.distances_cm, self.avg
        w = np.diff(d)
        rows = np.zeros((self.ref.shape[0], 4, d.shape[0]))
        rows[:, 0], rows[:, 2] = self.ref, self.std
        rows[:, 1, 1:] = np.diff(self.ref, axis=1) / w
        rows[:, 3, 1:] = np.diff(self.std, axis=1) / w
        inv = np.zeros((3, d.shape[0]))
        inv[0] = a
        inv[1, 1:] = 1.0 - d[:-1] / d[-1]
        drop = a[:-1] - a[1:]  # the avg row falls with distance; a flat or rising segment maps to its start
        inv[2, 1:] = np.where(drop > 0, w / d[-1] / np.where(drop > 0, drop, 1.0), 0.0)
        object.__setattr__(self, "row_coef", rows)
        object.__setattr__(self, "avg_coef", inv)


class TableError(ValueError):
    """A sensor table that cannot be used; the message names the file and what is wrong."""


def load_ir_table(path: str | Path | None = None) -> IRTable:
    """Read a table in the format of `epuck_ir_samples.csv` (documented in docs/sensor-tables.md), checked:
    increasing distances, one avg row, a std row for every ref row, every row as long as the header, every
    value finite and at least 0."""
    where = path if path is not None else "epuck_ir_samples.csv"
    try:
        if path is None:
            text = resources.files("hevo.data").joinpath("epuck_ir_samples.csv").read_text()
        else:
            text = read_input_text(Path(path), "an IR table")
        rows = [r for r in csv.reader(line for line in text.splitlines() if not line.startswith("#"))]
        header, body = rows[0], [r for r in rows[1:] if r]
        if header[:3] != ["kind", "robot", "sensor"]:
            raise TableError(f"{where}: the header must start kind,robot,sensor then the distances d0.0,d0.5,...")
        dist = np.array([float(h[1:]) for h in header[3:]])
        avg = None
        ref: dict[tuple[str, str], np.ndarray] = {}
        std: dict[tuple[str, str], np.ndarray] = {}
        for n, (kind, robot, sensor, *vals) in enumerate(body, 2):
            v = np.array([float(x) for x in vals])
            if len(v) != len(dist) or not np.isfinite(v).all() or (v < 0).any():
                raise TableError(f"{where}: row {n} ({kind},{robot},{sensor}): expected {len(dist)} finite values >= 0")
            if kind == "avg":
                avg = v
            elif kind == "ref":
                ref[(robot, sensor)] = v
            elif kind == "std":
                std[(robot, sensor)] = v
            else:
                raise TableError(f"{where}: row {n}: kind {kind!r}, expected avg, ref or std")
    except TableError:
        raise
    except NotText as exc:
        raise TableError(str(exc)) from None
    except FileNotFoundError:
        raise TableError(f"{where}: no such IR table") from None
    except (OSError, UnicodeDecodeError, ValueError, IndexError) as exc:
        raise TableError(f"{where}: not an IR table in the format of docs/sensor-tables.md ({exc})") from None
    if avg is None or not ref or set(ref) != set(std):
        raise TableError(f"{where}: needs one avg row and matching ref/std rows")
    if len(dist) < 2 or np.any(np.diff(dist) <= 0):
        raise TableError(f"{where}: the distances (header d...) must increase")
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
def ir_raw(dist: np.ndarray, coef: np.ndarray, r: int, d: float, z: float) -> float:
    """Raw value at distance `d` of reference row `r` (`coef` is `IRTable.row_coef`) plus `z * floor(std)` (z a
    standard normal draw), the std interpolated too.

    One table search serves both rows; the caller passes z = 0 for a noiseless reading.  The row is indexed,
    not taken as a view: a view is a new reference, counted by atomic operations, four a control cycle.
    """
    n = dist.shape[0]
    if d <= dist[0]:
        return coef[r, 0, 0] + z * np.floor(coef[r, 2, 0])
    if d >= dist[n - 1]:
        return coef[r, 0, n - 1] + z * np.floor(coef[r, 2, n - 1])
    i = 1
    while dist[i] < d:
        i += 1
    u = d - dist[i - 1]
    return coef[r, 0, i - 1] + u * coef[r, 1, i] + z * np.floor(coef[r, 2, i - 1] + u * coef[r, 3, i])


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def raw_to_input(dist: np.ndarray, inv: np.ndarray, raw: float) -> float:
    """Network input from a raw IR value: inverse interpolation in the avg row (`IRTable.avg_coef`), then
    1 - d'/D, D the table's last distance (12 cm); at or below the avg row's value there (its floor), 0.

    The avg row is not monotone at its far end (8.75 at 11 cm, 9.405 at 12 cm); the first segment from 0 cm
    that brackets `raw` is used, as JBotEvolver did.
    """
    n = dist.shape[0]
    if raw <= inv[0, n - 1]:
        return 0.0
    if raw >= inv[0, 0]:
        return 1.0
    for i in range(1, n):
        hi = inv[0, i - 1]
        if inv[0, i] <= raw <= hi:
            v = inv[1, i] - (hi - raw) * inv[2, i]
            return v if v > 0.0 else 0.0
    return 0.0


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def ir_raw_jbot(dist: np.ndarray, coef: np.ndarray, r: int, d: float, z: float) -> float:
    """JBotEvolver's EpuckIRSensor.distanceToSensor: 0 from the table's last distance (12 cm) on; else row `r`
    (`coef` is `IRTable.row_coef`) interpolated, plus `z * int(std)` of the first table distance at or beyond
    `d` (none at 0 cm)."""
    n = dist.shape[0]
    if d >= dist[n - 1]:
        return 0.0
    if d <= dist[0]:
        return coef[r, 0, 0]
    i = 1
    while dist[i] < d:
        i += 1
    return coef[r, 0, i - 1] + (d - dist[i - 1]) * coef[r, 1, i] + z * np.floor(coef[r, 2, i])


@dataclass(frozen=True)
class LightTable:
    """Measured ambient-light readings against the distance (cm) to a light: per sensor a row and its std."""

    distances_cm: np.ndarray  # (K,)
    ref: np.ndarray  # (R, K), falling towards the light (higher = darker)
    std: np.ndarray  # (R, K)


@cache
def default_light_table() -> LightTable:
    text = resources.files("hevo.data").joinpath("epuck_light_samples.csv").read_text()
    rows = [r for r in csv.reader(line for line in text.splitlines() if not line.startswith("#")) if r]
    header, body = rows[0], rows[1:]
    dist = np.array([float(h[1:]) for h in header[2:]])
    ref = {r[1]: [float(v) for v in r[2:]] for r in body if r[0] == "ref"}
    std = {r[1]: [float(v) for v in r[2:]] for r in body if r[0] == "std"}
    keys = sorted(ref)
    return LightTable(dist, np.array([ref[k] for k in keys]), np.array([std[k] for k in keys]))


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def light_input(dist: np.ndarray, ref: np.ndarray, std: np.ndarray, d: float, z: float) -> float:
    """JBotEvolver's EpuckLightSensor for a light `d` cm from the sensor: the row's reading there plus
    `z * int(std)` of the upper bracket (0 from the table's last distance on), mapped back through the same
    row to a distance d' and to 1 - d'/13, then any value above 0.1 to 1.  A reading of 0 (a light 13 cm or
    more away) is below the row's first value and maps to 1, as it did in JBotEvolver."""
    n = dist.shape[0]
    raw = 0.0
    if d < dist[n - 1]:
        if d <= dist[0]:
            raw = ref[0]
        else:
            i = 1
            while dist[i] < d:
                i += 1
            f = (d - dist[i - 1]) / (dist[i] - dist[i - 1])
            raw = ref[i - 1] + f * (ref[i] - ref[i - 1]) + z * np.floor(std[i])
    if raw >= ref[n - 1]:
        return 0.0
    v = 0.0
    for i in range(n):
        if raw < ref[i]:
            if i == 0:
                v = 1.0
            else:
                f = (raw - ref[i - 1]) / (ref[i] - ref[i - 1])
                v = 1.0 - (dist[i - 1] + f * (dist[i] - dist[i - 1])) / dist[n - 1]
            break
    return 1.0 if v > 0.1 else v
