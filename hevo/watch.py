"""`hevo watch`: one episode of a trained tree as a self-contained HTML page (docs/watch.md).

The episode runs in the batched simulator, recorded; the page embeds the arena (walls, lights, the goal, the
teammate; in the two rooms the doors, open or closed, the buttons and the dust spots on the floor), the robot's
pose, its IR fans (shaded by each sensor's reading), the sensor values and which
primitive held control at every step, and animates them with play, pause and a scrub bar.  No network: the
data and the script are in the one file.  `page_for_log` does the same for an off-board log, which has no
poses: the time series only.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np

from hevo.epuck import CONTROL_PERIOD_S
from hevo.evaluate import Subject, evaluate, keyed
from hevo.sim.world import IR_ANGLES_DEG, IR_RANGE, ROBOT_RADIUS, SENSORS, TIME_EXPIRED

STATUS = {0: "time expired", 1: "reached the goal", 2: "collided", 3: "wrong way"}
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22")


def _r(a: np.ndarray, nd: int = 4) -> list:
    return np.round(np.asarray(a, dtype=np.float64), nd).tolist()


def episode(subject: Subject, genome: np.ndarray, config: int, sample: int, steps: int) -> dict:
    """Run one post-evaluation-style sample of `config` and return what the page draws."""
    seed = subject.config.evolution.seed
    batch = subject.task.samples([keyed(seed, 11, config, sample)], [config])
    ev = evaluate(subject, genome[None], batch, record=1)
    out, rec = ev.outcomes, ev.recording
    n = int(out.steps[0])
    prog = subject.program
    r0, r1 = batch.rect_start[0], batch.rect_start[1]
    l0, l1 = batch.light_start[0], batch.light_start[1]
    names = [prog.names[int(k)] for k in rec.leaves[0, :n]]
    primitives = sorted(set(names), key=names.index)
    status = int(out.status[0])
    doors = batch.rect_door[r0:r1]
    two_rooms = bool(doors.any()) or not np.isnan(batch.dust_events[0, 0, 0])
    world = rec.world[0, :n] if two_rooms else np.zeros((n, 1))
    spots = [[xy for xy in _r(w[1:].reshape(-1, 2), 3) if xy[0] == xy[0]] for w in world]  # NaN: no spot
    buttons = batch.buttons[0]
    return {
        "kind": "episode",
        "title": f"{subject.config.name} on {subject.config.task}, configuration {config}, sample {sample}",
        "dt": CONTROL_PERIOD_S,
        "rects": _r(batch.rects[r0:r1]),
        "lights": _r(batch.lights[l0:l1]),
        "goal": _r(batch.goal[0]),
        "teammate": None if np.isnan(batch.teammate[0, 0]) else _r(batch.teammate[0]),
        "doors": np.flatnonzero(doors).tolist(),
        "doors_open": world[:, 0].astype(int).tolist() if two_rooms else [],
        "buttons": _r(buttons[~np.isnan(buttons[:, 0])]),
        "spots": spots if two_rooms else [],
        "radius": ROBOT_RADIUS,
        "ir": {"angles_deg": list(IR_ANGLES_DEG), "range": IR_RANGE, "opening_deg": 70.0},
        "poses": _r(rec.poses[0, :n], 4),
        "sensors": _r(rec.sensors[0, :n], 3),
        "sensor_names": list(SENSORS),
        "read": sorted(prog.sensors_read()),
        "active": [primitives.index(v) for v in names],
        "primitives": primitives,
        "colours": [PALETTE[i % len(PALETTE)] for i in range(len(primitives))],
        "outcome": f"{STATUS.get(status, status)} after {n} control cycles"
        + ("" if status != TIME_EXPIRED else f" (of {steps})"),
    }


def log_data(rows: list[dict], title: str) -> dict:
    """An off-board log's cycles for the page: inputs, speeds and the active primitive (no poses)."""
    names = [r["active"] for r in rows]
    primitives = sorted(set(names), key=names.index)
    return {
        "kind": "log",
        "title": title,
        "dt": float(np.median(np.diff([r["t"] for r in rows]))) if len(rows) > 1 else CONTROL_PERIOD_S,
        "sensors": [[round(float(v), 3) for v in r["inputs"]] for r in rows],
        "sensor_names": list(SENSORS),
        "read": [j for j in range(len(SENSORS)) if any(r["inputs"][j] for r in rows)] or [0, 1, 2, 3],
        "speeds": [r["speeds"] for r in rows],
        "active": [primitives.index(v) for v in names],
        "primitives": primitives,
        "colours": [PALETTE[i % len(PALETTE)] for i in range(len(primitives))],
        "outcome": f"{len(rows)} control cycles logged",
    }


def write_page(data: dict, out: Path) -> Path:
    """The page: the HTML template with `data` embedded as JSON (written atomically)."""
    html = resources.files("hevo").joinpath("watch.html").read_text()
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")  # never ends the script element
    text = html.replace("/*DATA*/null", payload).replace("{{title}}", _escape(data["title"]))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out)
    return out


def _escape(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
