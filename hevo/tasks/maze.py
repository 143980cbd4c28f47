"""JBotEvolver maze files and the maze tasks built on them (docs/mazes.md, paper §5.2.2).

A maze file lists cells (`W;x;y;top;right;bottom;left`, in cell units, 1 = wall), the cell path of each sample
(`S;i;j;...`, indices into the W lines), lights (`L;x;y;samples...`) and buttons (`B;x;y;...`), in cell units.  Format:
docs/mazes.md.  Cells are 0.3 m (+-0.01 m per sample), walls 0.1 m thick on the cell boundaries.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from hevo.files import NotText, read_input_text
from hevo.sim.world import REGION_GOAL, REGION_NEUTRAL, REGION_WRONG, SampleBuilder, sensor_personality

CELL = 0.3
CELL_JITTER = 0.01
WALL = 0.1
START_JITTER = 0.05
HEADING_JITTER_DEG = 20.0


class MazeFileError(ValueError):
    pass


@dataclass(frozen=True)
class Maze:
    """A parsed maze file, in cell units."""

    name: str
    cells: np.ndarray  # (n, 2) int: x, y
    walls: np.ndarray  # (n, 4) bool: top, right, bottom, left
    paths: tuple[tuple[int, ...], ...]
    lights: tuple[tuple[float, float, frozenset[int]], ...]
    buttons: tuple[tuple[float, float, tuple[bool, ...]], ...] = ()  # B;x;y;top;right;bottom;left (two rooms)

    def mirrored(self) -> Maze:
        """Left-right mirror image: x -> -x, left and right walls swapped (Turn Right from Turn Left)."""
        return Maze(
            name=self.name + "-mirror",
            cells=self.cells * np.array([-1, 1]),
            walls=self.walls[:, [0, 3, 2, 1]],
            paths=self.paths,
            lights=tuple((-x, y, s) for x, y, s in self.lights),
            buttons=tuple((-x, y, (t, lf, b, r)) for x, y, (t, r, b, lf) in self.buttons),
        )

    def wall_segments(self) -> np.ndarray:
        """Merged wall segments in cell units: rows (x0, y0, x1, y1), horizontal or vertical.

        Collinear walls of neighbouring cells are merged so that no ray meets an internal end face.
        """
        horiz: dict[float, list[tuple[float, float]]] = defaultdict(list)
        vert: dict[float, list[tuple[float, float]]] = defaultdict(list)
        for (cx, cy), (top, right, bottom, left) in zip(self.cells, self.walls, strict=True):
            if top:
                horiz[cy + 0.5].append((cx - 0.5, cx + 0.5))
            if bottom:
                horiz[cy - 0.5].append((cx - 0.5, cx + 0.5))
            if right:
                vert[cx + 0.5].append((cy - 0.5, cy + 0.5))
            if left:
                vert[cx - 0.5].append((cy - 0.5, cy + 0.5))
        segs = []
        for y, spans in horiz.items():
            for a, b in _union(spans):
                segs.append((a, y, b, y))
        for x, spans in vert.items():
            for a, b in _union(spans):
                segs.append((x, a, x, b))
        return np.array(sorted(segs), dtype=np.float64).reshape(-1, 4)


def _union(spans: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[list[float]] = []
    for a, b in sorted(spans):
        if out and a <= out[-1][1] + 1e-9:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


MAX_CELL = 1000  # cell coordinates, in cells (300 m)


def is_maze_file(name: str) -> bool:
    """Whether a `mazes` entry names a file (a .txt path) rather than a shipped maze."""
    return name.endswith(".txt")


def split_entry(entry: str) -> tuple[str, str]:
    """`NAME:K` -> (NAME, "K"); an entry without a path index -> (entry, "")."""
    name, _, k = entry.rpartition(":")
    return (name, k) if name and k.isdigit() else (entry, "")


def maze_path(name: str) -> Path:
    """A shipped maze (`tmaze0`) or a file path (made absolute from the node or tree file by hevo.config)."""
    p = Path(name)
    if is_maze_file(name):
        if not p.is_file():
            raise MazeFileError(f"{name}: no such maze file")
        return p
    shipped = resources.files("hevo.data").joinpath("mazes", f"{name}.txt")
    if shipped.is_file():
        return Path(str(shipped))
    raise MazeFileError(f"no maze named {name!r} (shipped mazes: {', '.join(shipped_mazes())})")


def shipped_mazes() -> list[str]:
    d = resources.files("hevo.data").joinpath("mazes")
    return sorted(p.name[:-4] for p in d.iterdir() if p.name.endswith(".txt"))


def load_maze(name: str) -> Maze:
    path = maze_path(name)
    try:
        text = read_input_text(path, "a maze file (docs/mazes.md)")
    except NotText as exc:
        raise MazeFileError(str(exc)) from None
    cells, walls, paths, lights, buttons = [], [], [], [], []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        kind, *f = line.split(";")
        try:
            if kind == "W":
                if len(f) != 6:
                    raise ValueError("expected W;x;y;top;right;bottom;left")
                x, y = int(f[0]), int(f[1])
                if abs(x) > MAX_CELL or abs(y) > MAX_CELL:
                    raise ValueError(f"cell ({x}, {y}) lies beyond {MAX_CELL} cells from the origin")
                if (x, y) in cells:
                    raise ValueError(f"cell ({x}, {y}) is given twice (first at W line {cells.index((x, y))})")
                cells.append((x, y))
                walls.append(tuple(int(v) != 0 for v in f[2:]))
            elif kind == "S":
                paths.append(tuple(int(v) for v in f))
            elif kind == "L":
                if len(f) < 2:
                    raise ValueError("expected L;x;y and the configurations the light is on in")
                lights.append((_coord(f[0]), _coord(f[1]), frozenset(int(v) for v in f[2:])))
            elif kind == "B":
                if len(f) != 6:
                    raise ValueError("expected B;x;y;top;right;bottom;left")
                buttons.append((_coord(f[0]), _coord(f[1]), tuple(int(v) != 0 for v in f[2:])))
            else:
                raise ValueError(f"unknown line kind {kind!r} (expected W, S, L or B)")
        except ValueError as exc:
            raise MazeFileError(f"{path}:{lineno}: {exc}") from None
    if not cells:
        raise MazeFileError(f"{path}: no W lines (cells)")
    n = len(cells)
    for k, p in enumerate(paths):
        if len(p) < 2 or any(i < 0 or i >= n for i in p):
            raise MazeFileError(f"{path}: path {p} must list at least 2 cells among 0..{n - 1}")
        if p[0] == p[-1]:
            raise MazeFileError(f"{path}: path {k} starts where it ends (cell {p[0]}): there is nothing to solve")
        for a, b in zip(p[:-1], p[1:], strict=True):
            if problem := _step_problem(cells, walls, a, b):
                raise MazeFileError(f"{path}: path {k} goes from cell {a} to cell {b}, which {problem}")
    return Maze(
        path.stem,
        np.array(cells, dtype=np.int64),
        np.array(walls, dtype=bool),
        tuple(paths),
        tuple(lights),
        tuple(buttons),
    )


def _coord(v: str) -> float:
    x = float(v)
    if not np.isfinite(x) or abs(x) > MAX_CELL:
        raise ValueError(f"coordinate {v.strip()} must be a finite number of cells within {MAX_CELL} of the origin")
    return x


_DIRS = {(0, 1): (0, 2), (1, 0): (1, 3), (0, -1): (2, 0), (-1, 0): (3, 1)}  # step -> (wall leaving, wall entering)


def _step_problem(cells: list, walls: list, a: int, b: int) -> str | None:
    """Why the robot cannot drive from cell a to cell b of a path (None: it can)."""
    d = (cells[b][0] - cells[a][0], cells[b][1] - cells[a][1])
    if d not in _DIRS:
        return "is not its neighbour"
    out, into = _DIRS[d]
    if walls[a][out] or walls[b][into]:
        return "a wall separates"
    return None


@dataclass(frozen=True)
class MazeConfig:
    """One environment configuration: a maze and one of its paths."""

    maze: Maze
    path: int


def maze_configs(names: list[str], mirror: bool = False) -> list[MazeConfig]:
    """One configuration per path of each maze; `NAME:K` takes only path K (0-based) of maze NAME."""
    out = []
    for entry in names:
        name, k = split_entry(entry)
        m = load_maze(name)
        if not m.paths:
            raise MazeFileError(f"maze {name!r} has no S line (sample path), so it cannot define a maze task")
        if k and int(k) >= len(m.paths):
            raise MazeFileError(f"{entry!r}: maze {name!r} has {len(m.paths)} path(s), numbered from 0")
        if mirror:
            m = m.mirrored()
        out.extend(MazeConfig(m, i) for i in ([int(k)] if k else range(len(m.paths))))
    return out


_WALL_AHEAD = {(0, 1): 0, (1, 0): 1, (0, -1): 2, (-1, 0): 3}  # travel direction -> wall index (top, right ...)


# JBotEvolver counts the robot in a goal or forbidden square when its bounding box meets the middle half of the
# cell (TMazeEnvironment.checkIntersection): its centre within s/4 + 3.75 cm of the cell's centre, 3/8 of a
# 0.3 m cell.  Region maps that need it are drawn in eighths of a cell, the squares' labels on the middle 6 x 6.
SQUARE_SUB = 8


def middle_squares(labels: np.ndarray, cells: list[tuple[int, int]]) -> np.ndarray:
    """A (ny, nx) cell-region map drawn SQUARE_SUB times finer, where each (row, column) of `cells` keeps its
    label only in its middle square (3/8 of a cell either side of its centre) and is neutral around it."""
    k = SQUARE_SUB
    fine = np.repeat(np.repeat(labels, k, axis=0), k, axis=1)
    for j, i in cells:
        lab = labels[j, i]
        fine[j * k : (j + 1) * k, i * k : (i + 1) * k] = REGION_NEUTRAL
        fine[j * k + 1 : (j + 1) * k - 1, i * k + 1 : (i + 1) * k - 1] = lab
    return fine


def first_turn(m: Maze, path: tuple[int, ...] | list[int]) -> int | None:
    """Index in `path` of the cell where the path first changes direction (None: it never turns)."""
    d = m.cells[path[1]] - m.cells[path[0]]
    return next(
        (i for i in range(1, len(path) - 1) if not np.array_equal(m.cells[path[i + 1]] - m.cells[path[i]], d)), None
    )


def turns_beside_straight_way(conf: MazeConfig) -> bool:
    """Whether the path's first turn is a side opening beside a straight way on (no wall ahead there): the shape
    of every junction on Return to Room's way back, where a parent sees the opening only as it passes it."""
    m = conf.maze
    path = m.paths[conf.path]
    i = first_turn(m, path)
    if i is None:
        return False
    d = m.cells[path[1]] - m.cells[path[0]]
    return not m.walls[path[i], _WALL_AHEAD[int(d[0]), int(d[1])]]


def add_maze_sample(
    b: SampleBuilder,
    conf: MazeConfig,
    rng: np.random.Generator,
    *,
    cfg: int,
    n_ir_rows: int,
    off_path_is_wrong: bool,
    approach: tuple[float, float] | None = None,
    wrong_exits_only: bool = False,
    squares: bool = False,
    face_north: bool = False,
) -> None:
    """Randomise one sample of a maze configuration and append it to the builder.

    Wrong cells end the sample: with `off_path_is_wrong` every cell off the sample's path, or with
    `wrong_exits_only` (and `off_path_is_wrong`) only the last cells of the maze's other paths, JBotEvolver's
    forbidden squares (TMazeEnvironment: the exits this sample must not take).  With `squares` the goal and the
    forbidden exits count only in their middle squares, as JBotEvolver's (`middle_squares`); else in the whole
    cell.

    `approach` (m, a range) moves the start along the path's straight approach to that distance before the
    centre of its first turn's cell (never further back than the file's start): a behaviour arbitrator can
    choose a turn only once it senses the opening, so the turn starts (is reset) close to the junction.

    The robot starts facing its path's first step, or with `face_north` up the maze files' y axis (heading
    pi/2), as JBotEvolver starts every maze (the robot's `orientation=90`, mirrored mazes too): in some turn
    mazes it then faces a wall or a dead end, the paper's "hard starting poses"; both +- 20 degrees."""
    m = conf.maze
    path = m.paths[conf.path]
    s = CELL + rng.uniform(-CELL_JITTER, CELL_JITTER)
    segs = m.wall_segments() * s
    h = WALL / 2
    rects = np.stack(
        [segs[:, 0] - h, segs[:, 1] - h, segs[:, 2] + h, segs[:, 3] + h],
        axis=1,
    )
    c0 = m.cells[path[0]].astype(float)
    c1 = m.cells[path[1]].astype(float)
    heading = np.pi / 2 if face_north else np.arctan2(*(c1 - c0)[::-1])
    heading += np.radians(rng.uniform(-HEADING_JITTER_DEG, HEADING_JITTER_DEG))
    sx, sy = c0 * s + rng.uniform(-START_JITTER, START_JITTER, size=2)
    if approach is not None:
        d = c1 - c0
        turn = first_turn(m, path)
        if turn is not None:  # paths that start at their turn (or never turn) keep the file's start
            back = min(rng.uniform(*approach), turn * s)
            sx, sy = sx + (turn * s - back) * d[0], sy + (turn * s - back) * d[1]
    goal = m.cells[path[-1]] * s
    # region map over the cells' bounding box
    lo = m.cells.min(axis=0)
    hi = m.cells.max(axis=0)
    nx, ny = hi - lo + 1
    labels = np.full((ny, nx), REGION_WRONG, dtype=np.int8)
    on_path = set(path)
    wrong = set(range(len(m.cells))) - on_path if off_path_is_wrong else set()
    if wrong_exits_only:
        wrong &= {p[-1] for p in m.paths}
    for i, (cx, cy) in enumerate(m.cells):
        lab = REGION_WRONG if i in wrong else REGION_NEUTRAL
        labels[cy - lo[1], cx - lo[0]] = lab
    gx, gy = m.cells[path[-1]]
    labels[gy - lo[1], gx - lo[0]] = REGION_GOAL
    geom = ((lo[0] - 0.5) * s, (lo[1] - 0.5) * s, s, s)
    if squares:
        ends = [(gy - lo[1], gx - lo[0])] + [
            (cy - lo[1], cx - lo[0]) for k, (cx, cy) in enumerate(m.cells) if k in wrong
        ]
        labels = middle_squares(labels, ends if wrong_exits_only else ends[:1])
        geom = (geom[0], geom[1], s / SQUARE_SUB, s / SQUARE_SUB)
    lights = np.array([(x * s, y * s) for x, y, on in m.lights if conf.path in on], dtype=np.float64)
    rows, offs = sensor_personality(rng, n_ir_rows)
    b.add(
        rects=rects,
        start=(sx, sy, heading),
        goal=(goal[0], goal[1]),
        goal_dist=float(np.hypot(goal[0] - sx, goal[1] - sy)),
        region_geom=geom,
        region_labels=labels,
        region_outside=REGION_WRONG,
        lights=lights.reshape(-1, 2),
        ir_rows=rows,
        ir_offsets=offs,
        seed=int(rng.integers(0, 2**63)),
        cfg=cfg,
        cell=s,
        path=m.cells[list(path)] * s,
    )
