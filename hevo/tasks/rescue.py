"""The rescue arena (paper §5, Fig. 3): a room with boxes whose one exit opens into the double T-maze.

The room (sides 1.00-1.20 m, 2-3 boxes of 5-20 cm) sits below the maze's start corridor, the exit at a random
place along its top wall.  The teammate waits at the end of the arm the lights point to; once the robot comes
within the near-robot range it follows the robot's trail back.  The sample runs in three phases, each with its
own region labels and waypoint:

    room    the exit leads into the maze (ADVANCE); waypoint: the exit
    maze    wrong arms end the sample; the near-robot sensor firing ends the phase; waypoint: the teammate
    return  wrong arms end the sample, the room is the goal; waypoint: the exit

"Return to Room" is the same arena with the robot (and its teammate) starting at the end of one of the four
arms with a random heading, in the return phase only: in the whole rescue the robot meets its teammate facing
the arm's dead end, so Return to Room must start by turning round.

The maze phase alone (`mode="maze"`) starts the robot where the main arbitrator hands it to "Solve Maze" in
the whole rescue: just past the door line in the start corridor, the room open behind it, facing the maze.
"""

from __future__ import annotations

import numpy as np

from hevo.sim.world import (
    REGION_ADVANCE,
    REGION_GOAL,
    REGION_NEUTRAL,
    REGION_WRONG,
    ROBOT_RADIUS,
    SampleBuilder,
    sensor_personality,
)
from hevo.tasks.maze import (
    CELL,
    CELL_JITTER,
    HEADING_JITTER_DEG,
    SQUARE_SUB,
    START_JITTER,
    WALL,
    Maze,
    middle_squares,
)
from hevo.tasks.room import _overlaps, centre_start

PHASES = ("room", "maze", "return")


def _maze_rects(m: Maze, s: float, start_cell: int) -> np.ndarray:
    walls = m.walls.copy()
    walls[start_cell, 2] = False  # the start corridor opens into the room below
    open_maze = Maze(m.name, m.cells, walls, m.paths, m.lights)
    segs = open_maze.wall_segments() * s
    h = WALL / 2
    return np.stack([segs[:, 0] - h, segs[:, 1] - h, segs[:, 2] + h, segs[:, 3] + h], axis=1)


def add_rescue_sample(
    b: SampleBuilder,
    m: Maze,
    path: int,
    rng: np.random.Generator,
    *,
    cfg: int,
    n_ir_rows: int,
    mode: str,
    side: tuple[float, float] = (1.0, 1.2),
    box_side: tuple[float, float] = (0.05, 0.2),
    three_boxes_above: float = 1.1,
    start_heading: str = "in",
    start_depth: tuple[float, float] = (0.0, 0.1),
    heading_jitter_deg: float = 30.0,
    wrong_exits_only: bool = True,
    start_at_centre: bool = True,
) -> None:
    """One sample of the rescue (`mode="rescue"`), of Return to Room (`mode="return"`) or of the maze phase
    alone (`mode="maze"`) on `path` of `m`.  In the maze and return phases the wrong cells are the other paths'
    ends (`wrong_exits_only`: JBotEvolver's forbidden squares, which, like the maze phase's goal, count only in
    their middle squares, hevo.tasks.maze.middle_squares), or every maze cell off the path (hevo 0.1)."""
    s = CELL + rng.uniform(-CELL_JITTER, CELL_JITTER)
    cells = m.paths[path]
    start_cell = cells[0]
    sx0, sy0 = m.cells[start_cell]
    y_door = (sy0 - 0.5) * s  # the boundary between the start corridor and the room
    half_exit = s / 2 - WALL / 2
    # the room: interior [x0, x0 + w] x [y_top - h, y_top], its top wall centred on the door line
    w, h = rng.uniform(*side, size=2)
    y_top = y_door - WALL / 2
    x_door = sx0 * s
    x0 = rng.uniform(x_door - w + 0.1 + half_exit, x_door - 0.1 - half_exit)
    t = WALL
    rects = [
        (x0 - t, y_top - h - t, x0 + w + t, y_top - h),  # bottom
        (x0 - t, y_top - h - t, x0, y_top + t),  # left
        (x0 + w, y_top - h - t, x0 + w + t, y_top + t),  # right
        (x0 - t, y_top, x_door - half_exit, y_top + t),  # top, left of the door
        (x_door + half_exit, y_top, x0 + w + t, y_top + t),  # top, right of the door
    ]
    n_boxes = 3 if (w + h) / 2 >= three_boxes_above else 2
    boxes: list[tuple[float, float, float, float]] = []
    door_zone = (x_door - 0.25, y_top - 0.25, x_door + 0.25, y_top)
    for _ in range(200):
        if len(boxes) == n_boxes:
            break
        bw, bh = rng.uniform(*box_side, size=2)
        cx = rng.uniform(x0 + 0.1 + bw / 2, x0 + w - 0.1 - bw / 2)
        cy = rng.uniform(y_top - h + 0.1 + bh / 2, y_top - 0.1 - bh / 2)
        box = (cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2)
        if _overlaps(box, door_zone, 0.0) or any(_overlaps(box, o, 0.1) for o in boxes):
            continue
        boxes.append(box)
    all_rects = np.concatenate([_maze_rects(m, s, start_cell), np.array(rects + boxes)])

    # region map in maze cells, extended down over the room
    on_path = set(cells)
    goal_cell = cells[-1]
    wrong_cells = set(range(len(m.cells))) - on_path
    if wrong_exits_only:
        wrong_cells &= {p[-1] for p in m.paths}
    lo = m.cells.min(axis=0).copy()
    hi = m.cells.max(axis=0).copy()
    lo[0] = min(lo[0], int(np.floor((x0 - t) / s + 0.5)))
    hi[0] = max(hi[0], int(np.floor((x0 + w + t) / s + 0.5)))
    lo[1] = int(np.floor((y_top - h - t) / s + 0.5))
    nx, ny = hi - lo + 1
    maze_at = {(int(cx), int(cy)): i for i, (cx, cy) in enumerate(m.cells)}
    layers = np.full((3, ny, nx), REGION_NEUTRAL, dtype=np.int8)
    for j in range(ny):
        for i in range(nx):
            c = (int(i + lo[0]), int(j + lo[1]))
            if c[1] < sy0:  # the room (below the start corridor)
                layers[2, j, i] = REGION_GOAL
            elif c in maze_at:
                k = maze_at[c]
                layers[0, j, i] = REGION_ADVANCE
                wrong = k in wrong_cells
                layers[1, j, i] = REGION_WRONG if wrong else REGION_NEUTRAL
                layers[2, j, i] = REGION_WRONG if wrong else REGION_NEUTRAL
    teammate = tuple(m.cells[goal_cell] * s)
    exit_pt = (x_door, y_door)
    lights = np.array([(x * s, y * s) for x, y, on in m.lights if path in on], dtype=np.float64).reshape(-1, 2)

    if mode == "rescue":  # in the room: near its centre (hevo.tasks.room.centre_start) or, hevo 0.1, anywhere
        clear = ROBOT_RADIUS + 0.02
        if start_at_centre:
            px, py = centre_start(rng, x0 + w / 2, y_top - h / 2, boxes, clear)
        else:
            for _ in range(1000):
                px = rng.uniform(x0 + clear, x0 + w - clear)
                py = rng.uniform(y_top - h + clear, y_top - clear)
                if not any(_overlaps((px, py, px, py), o, clear) for o in boxes):
                    break
        start = (px, py, rng.uniform(-np.pi, np.pi))
        labels, waypoints, phase_on_near = layers, [exit_pt, teammate, exit_pt], 1
        goal, goal_dist = exit_pt, float(np.hypot(exit_pt[0] - px, exit_pt[1] - py))
        route = None  # scored by the phases' waypoints (f_monolithic, f_derived)
    elif mode == "return":
        # at the end of the arm: facing its dead end (JBotEvolver's `inverse` start in the paper's inversetmaze0
        # file, and how the robot meets its teammate in the whole rescue), out of it, either, or any heading.
        # As TMazeEnvironment places it: on the arm's centre line, up to START_JITTER back from the cell's centre
        # (never nearer the dead end), turned by up to HEADING_JITTER_DEG one way only; `any` jitters both
        # coordinates both ways and draws a uniform heading (examples/rescue's)
        end = m.cells[goal_cell].astype(float)
        if start_heading == "any":
            px, py = end * s + rng.uniform(-START_JITTER, START_JITTER, size=2)
            heading = rng.uniform(-np.pi, np.pi)
        else:
            out = m.cells[cells[-2]] - m.cells[goal_cell]
            px, py = end * s + out * rng.uniform(0.0, START_JITTER)
            heading = float(np.arctan2(out[1], out[0])) + np.radians(rng.uniform(0.0, HEADING_JITTER_DEG))
            if start_heading == "in" or (start_heading == "both" and rng.integers(0, 2)):
                heading += np.pi
            heading = float(np.angle(np.exp(1j * heading)))  # in [-pi, pi]
        start = (px, py, heading)
        teammate = (px, py)  # already found: it follows from the first cycle
        labels, waypoints, phase_on_near = layers[2], [exit_pt], -1
        goal, goal_dist = exit_pt, float(np.hypot(exit_pt[0] - px, exit_pt[1] - py))
        lights = np.zeros((0, 2))
        # JBotEvolver's inverse path, from the arm's end to the start square, on to the door into the room
        route = np.concatenate([m.cells[list(cells[::-1])] * s, [exit_pt]])
    elif mode == "maze":
        # past the door line by `start_depth`, facing up the start corridor
        px = x_door + rng.uniform(-START_JITTER, START_JITTER)
        py = y_door + rng.uniform(*start_depth)
        start = (px, py, np.pi / 2 + np.radians(rng.uniform(-heading_jitter_deg, heading_jitter_deg)))
        labels = layers[1].copy()
        gx, gy = m.cells[goal_cell]
        labels[gy - lo[1], gx - lo[0]] = REGION_GOAL
        waypoints, phase_on_near = [teammate], -1
        goal, goal_dist = teammate, float(np.hypot(teammate[0] - px, teammate[1] - py))
        route = m.cells[list(cells)] * s
    else:
        raise ValueError(f"unknown mode {mode!r}")
    geom = ((lo[0] - 0.5) * s, (lo[1] - 0.5) * s, s, s)
    if wrong_exits_only:
        ends = [(int(m.cells[k][1] - lo[1]), int(m.cells[k][0] - lo[0])) for k in sorted(wrong_cells)]
        if mode == "rescue":  # the room phase's layer has no squares
            labels = np.stack([middle_squares(labels[0], []), *(middle_squares(lay, ends) for lay in labels[1:])])
        else:
            gx, gy = m.cells[goal_cell]
            labels = middle_squares(labels, ends + ([(gy - lo[1], gx - lo[0])] if mode == "maze" else []))
        geom = (geom[0], geom[1], s / SQUARE_SUB, s / SQUARE_SUB)
    rows, offs = sensor_personality(rng, n_ir_rows)
    b.add(
        rects=all_rects,
        start=start,
        goal=goal,
        goal_dist=goal_dist,
        region_geom=geom,
        region_labels=labels,
        region_outside=REGION_NEUTRAL,
        waypoints=waypoints,
        phase_on_near=phase_on_near,
        lights=lights,
        teammate=teammate,
        ir_rows=rows,
        ir_offsets=offs,
        seed=int(rng.integers(0, 2**63)),
        cfg=cfg,
        cell=s,
        path=route,
    )
