"""`hevo calibrate`: the paper's sampling protocol for the IR sensors (§4), written as a sensor table.

For each distance (0 to 2 cm by 0.5 cm, then 3 to 12 cm by 1 cm) the user places an obstacle in front of the
sensors being calibrated and confirms; the robot is then sampled `seconds` x `rate` times (10 s at 10 Hz in the
paper).  The table has the format the simulator reads (hevo/data/epuck_ir_samples.csv, docs/sensor-tables.md):
one `ref` row (mean) and one `std` row per sensor, and the `avg` row over them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hevo.files import atomic_write_text
from hevo.robot.protocol import Link

DISTANCES_CM = (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0)


def calibrate(
    link: Link,
    sensors: list[int],
    robot: str,
    out: Path,
    confirm: Callable[[float], None],
    seconds: float = 10.0,
    rate: float = 10.0,
) -> np.ndarray:
    """Sample every distance after `confirm(distance)` returns; write the table; return (sensors, distances, 2)
    of mean and std."""
    stats = np.zeros((len(sensors), len(DISTANCES_CM), 2))
    n = max(1, int(round(seconds * rate)))
    for k, d in enumerate(DISTANCES_CM):
        confirm(d)
        vals = np.zeros((n, len(sensors)))
        for i in range(n):
            t0 = time.monotonic()
            r = link.cycle(0, 0)
            vals[i] = [r.prox[s] for s in sensors]
            time.sleep(max(0.0, 1.0 / rate - (time.monotonic() - t0)))
        stats[:, k, 0] = vals.mean(axis=0)
        stats[:, k, 1] = vals.std(axis=0)
    head = ",".join(f"d{d:.1f}" for d in DISTANCES_CM)
    lines = [
        f"# e-puck IR samples of robot {robot}, hevo calibrate ({seconds:g} s at {rate:g} Hz per distance).",
        "# kind=avg: the mean over all rows; kind=ref: one sensor each; kind=std: its standard deviation.",
        f"kind,robot,sensor,{head}",
        "avg,all,all," + ",".join(f"{v:.4f}" for v in stats[:, :, 0].mean(axis=0)),
    ]
    for j, s in enumerate(sensors):
        lines.append(f"ref,{robot},{s}," + ",".join(f"{v:.4f}" for v in stats[j, :, 0]))
        lines.append(f"std,{robot},{s}," + ",".join(f"{v:.4f}" for v in stats[j, :, 1]))
    atomic_write_text(out, "\n".join(lines) + "\n")
    return stats
