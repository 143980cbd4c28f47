"""What one batch of samples looks like to the kernel: arenas, start poses, goals, lights, teammates, and the
per-sample sensor personality (reference rows, offsets) and noise seed.

Tasks (`hevo.tasks`) build these; the kernel (`hevo.sim.kernel`) only reads them.  All arrays are plain numpy
so a batch can be saved, inspected and fed to any executor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hevo.sim.geometry import Grid, build_grid

# Robot constants (docs/simulator.md)
ROBOT_RADIUS = 0.0375
AXLE = 0.053
DT = 0.1
MAX_SPEED = 0.10
IR_RANGE = 0.14

# Sensors the kernel computes every step, in this order; node configs name them.
SENSORS = (
    "ir_front_right",  # IR0, -17 deg
    "ir_right",  # IR2, -90 deg
    "ir_left",  # IR5, +90 deg
    "ir_front_left",  # IR7, +17 deg
    "light_left",  # ambient of the +90 deg IR, flash detector
    "light_right",  # ambient of the -90 deg IR, flash detector
    "near_robot",  # teammate within range
    # two rooms (paper §7): eight dust-spot sensors around the body, two button sensors
    *(f"dust_{k}" for k in range(8)),  # at k * 45 deg from forward, left positive
    "button_left",  # +30 deg
    "button_right",  # -30 deg
)
IR_ANGLES_DEG = (-17.0, -90.0, 90.0, 17.0)
DUST_ANGLES_DEG = tuple(45.0 * k for k in range(8))
BUTTON_ANGLES_DEG = (30.0, -30.0)
ACTUATORS = ("wheel_left", "wheel_right")
CLEAN_ACTUATOR = "clean"  # a primitive's optional third output: clean a spot when above 0.5
MAX_BUTTONS = 2

# Region labels: what entering a region means for the sample.  ADVANCE moves a task in phases (rescue: room,
# maze, return) to its next phase; each phase has its own layer of labels.
REGION_NEUTRAL, REGION_GOAL, REGION_WRONG, REGION_ADVANCE = 0, 1, 2, 3
MAX_PHASES = 4

# Episode outcome status
TIME_EXPIRED, REACHED_GOAL, COLLIDED, WRONG_WAY = 0, 1, 2, 3


@dataclass
class SampleBatch:
    """S samples.  Rectangles and region labels are CSR-packed; `cfg` is each sample's configuration index."""

    rects: np.ndarray  # (N, 4) x0, y0, x1, y1
    rect_start: np.ndarray  # (S+1,)
    start: np.ndarray  # (S, 3) x, y, heading
    goal: np.ndarray  # (S, 2) point the fitness measures distance to (phase 0)
    goal_dist: np.ndarray  # (S,) D of the fitness functions
    region_geom: np.ndarray  # (S, 4) x0, y0, width and height of a region cell (a maze cell or a finer one)
    region_shape: np.ndarray  # (S, 2) nx, ny
    region_outside: np.ndarray  # (S,) label outside the map
    region_start: np.ndarray  # (S,) offset of the sample's labels (phase-major, then row-major y, x)
    region_labels: np.ndarray  # (M,) int8
    n_phases: np.ndarray  # (S,) layers of region labels
    waypoints: np.ndarray  # (S, MAX_PHASES, 2) the point each phase measures distance to
    waypoint_dist: np.ndarray  # (S, MAX_PHASES) D_i: from the previous waypoint (or the start) to this one
    phase_on_near: np.ndarray  # (S,) the phase that ends when the near-robot sensor fires (-1: none)
    rect_door: np.ndarray  # (N,) bool: the rectangle is a door, absent while the doors are open
    areas: np.ndarray  # (S, 2, 4) the two rooms' interiors (crossings, dust), NaN when there are none
    dust_events: np.ndarray  # (S, K, 2) where the k-th dust spot appears (every dust period), NaN: none
    buttons: np.ndarray  # (S, MAX_BUTTONS, 2) NaN when absent
    goal_radius: np.ndarray  # (S,) reaching within this of the waypoint (body edge) is the goal; 0: unused
    goal_on_doors: np.ndarray  # (S,) bool: opening the doors is the goal
    lights: np.ndarray  # (L, 2) positions of the lights active in each sample
    light_start: np.ndarray  # (S+1,)
    teammate: np.ndarray  # (S, 2), NaN when there is none
    ir_rows: np.ndarray  # (S, 4) reference row of each IR sensor
    ir_offsets: np.ndarray  # (S, 4) per-sensor gain offset
    seeds: np.ndarray  # (S,) uint64 noise seed
    cfg: np.ndarray  # (S,) environment configuration index
    cell: np.ndarray  # (S,) the sample's maze cell size in m (the region cell's unless the map is finer)
    path: np.ndarray  # (S, K, 2) centres of the squares of the sample's maze path, start to goal; NaN-padded

    @property
    def size(self) -> int:
        return self.start.shape[0]

    def grid(self) -> Grid:
        return build_grid(self.rects, self.rect_start, pad=ROBOT_RADIUS + IR_RANGE + 1e-6)


class SampleBuilder:
    """Accumulates samples one at a time (tasks use it), then packs them into a SampleBatch."""

    def __init__(self) -> None:
        self._rows: list[dict] = []

    def add(
        self,
        *,
        rects: np.ndarray,
        start: tuple[float, float, float],
        goal: tuple[float, float],
        goal_dist: float,
        region_geom: tuple[float, float, float, float],
        region_labels: np.ndarray,
        region_outside: int,
        waypoints: list[tuple[float, float]] | None = None,
        phase_on_near: int = -1,
        rect_door: np.ndarray | None = None,
        areas: np.ndarray | None = None,
        dust_events: np.ndarray | None = None,
        buttons: np.ndarray | None = None,
        goal_radius: float = 0.0,
        goal_on_doors: bool = False,
        lights: np.ndarray | None = None,
        teammate: tuple[float, float] | None = None,
        ir_rows: np.ndarray,
        ir_offsets: np.ndarray,
        seed: int,
        cfg: int,
        cell: float | None = None,
        path: np.ndarray | None = None,
    ) -> None:
        row = dict(locals())
        del row["self"]
        self._rows.append(row)

    def build(self) -> SampleBatch:
        rows = self._rows
        s = len(rows)
        rect_start = np.zeros(s + 1, dtype=np.int64)
        light_start = np.zeros(s + 1, dtype=np.int64)
        region_start = np.zeros(s, dtype=np.int64)
        total = 0
        waypoints = np.zeros((s, MAX_PHASES, 2))
        waypoint_dist = np.ones((s, MAX_PHASES))
        n_phases = np.zeros(s, dtype=np.int64)
        for i, r in enumerate(rows):
            lab = np.asarray(r["region_labels"])
            n_phases[i] = 1 if lab.ndim == 2 else lab.shape[0]
            wps = r["waypoints"] if r["waypoints"] is not None else [r["goal"]]
            if len(wps) != n_phases[i] or n_phases[i] > MAX_PHASES:
                raise ValueError(f"{len(wps)} waypoints for {n_phases[i]} phases (at most {MAX_PHASES})")
            prev = r["start"][:2]
            for q, w in enumerate(wps):
                waypoints[i, q] = w
                waypoint_dist[i, q] = max(float(np.hypot(w[0] - prev[0], w[1] - prev[1])), 1e-9)
                prev = w
            rect_start[i + 1] = rect_start[i] + len(r["rects"])
            n_l = 0 if r["lights"] is None else len(r["lights"])
            light_start[i + 1] = light_start[i] + n_l
            region_start[i] = total
            total += r["region_labels"].size
        lights = [r["lights"] for r in rows if r["lights"] is not None and len(r["lights"])]
        n_path = max([0 if r["path"] is None else len(r["path"]) for r in rows])
        path = np.full((s, max(n_path, 1), 2), np.nan)
        for i, r in enumerate(rows):
            if r["path"] is not None and len(r["path"]):
                path[i, : len(r["path"])] = r["path"]
        n_events = max([0 if r["dust_events"] is None else len(r["dust_events"]) for r in rows])
        dust = np.full((s, max(n_events, 1), 2), np.nan)
        areas = np.full((s, 2, 4), np.nan)
        buttons = np.full((s, MAX_BUTTONS, 2), np.nan)
        for i, r in enumerate(rows):
            if r["dust_events"] is not None and len(r["dust_events"]):
                dust[i, : len(r["dust_events"])] = r["dust_events"]
            if r["areas"] is not None:
                areas[i] = r["areas"]
            if r["buttons"] is not None and len(r["buttons"]):
                buttons[i, : len(r["buttons"])] = r["buttons"]
        return SampleBatch(
            rects=np.concatenate([np.asarray(r["rects"], dtype=np.float64).reshape(-1, 4) for r in rows]),
            rect_start=rect_start,
            start=np.array([r["start"] for r in rows], dtype=np.float64),
            goal=np.array([r["goal"] for r in rows], dtype=np.float64),
            goal_dist=np.array([r["goal_dist"] for r in rows], dtype=np.float64),
            region_geom=np.array([r["region_geom"] for r in rows], dtype=np.float64),
            region_shape=np.array([r["region_labels"].shape[-1:-3:-1] for r in rows], dtype=np.int64),
            region_outside=np.array([r["region_outside"] for r in rows], dtype=np.int8),
            region_start=region_start,
            region_labels=np.concatenate([r["region_labels"].ravel() for r in rows]).astype(np.int8),
            n_phases=n_phases,
            waypoints=waypoints,
            waypoint_dist=waypoint_dist,
            phase_on_near=np.array([r["phase_on_near"] for r in rows], dtype=np.int64),
            rect_door=np.concatenate(
                [
                    np.zeros(len(r["rects"]), dtype=bool)
                    if r["rect_door"] is None
                    else np.asarray(r["rect_door"], bool)
                    for r in rows
                ]
            ),
            areas=areas,
            dust_events=dust,
            buttons=buttons,
            goal_radius=np.array([r["goal_radius"] for r in rows], dtype=np.float64),
            goal_on_doors=np.array([r["goal_on_doors"] for r in rows], dtype=np.bool_),
            lights=np.concatenate(lights).astype(np.float64) if lights else np.zeros((0, 2)),
            light_start=light_start,
            teammate=np.array(
                [(np.nan, np.nan) if r["teammate"] is None else r["teammate"] for r in rows], dtype=np.float64
            ),
            ir_rows=np.array([r["ir_rows"] for r in rows], dtype=np.int64),
            ir_offsets=np.array([r["ir_offsets"] for r in rows], dtype=np.float64),
            seeds=np.array([r["seed"] for r in rows], dtype=np.uint64),
            cfg=np.array([r["cfg"] for r in rows], dtype=np.int64),
            cell=np.array([r["region_geom"][2] if r["cell"] is None else r["cell"] for r in rows], dtype=np.float64),
            path=path,
        )


def sensor_personality(rng: np.random.Generator, n_rows: int, offset: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """Per sample: each IR sensor takes a random reference row and a gain offset U(0, offset) of random sign."""
    rows = rng.integers(0, n_rows, size=4)
    offs = rng.uniform(0.0, offset, size=4) * rng.choice([-1.0, 1.0], size=4)
    return rows, offs
