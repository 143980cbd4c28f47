"""The two-rooms cleaning arena (paper §7, Fig. 7): two square rooms joined by a corridor behind two doors.

Rooms A (left) and B (right) have sides U(0.8, 1.2) m and sit at random heights; the corridor (0.4 m long,
0.18 m wide) joins A's right wall to B's left wall.  Both doors close it until a button is pushed; a button is
on the wall to the right of each door as seen from inside the room.  Dust spots appear every 10 s, each in the
room where the robot started with probability p (U(0, 1) per sample), at most 5 at a time; their places are
drawn when the sample is built, so every genome meets the same spots (common random numbers).  Post-evaluation
uses the paper's fixed rates instead (start room : other room = 1:0, 3:1, 1:1, 1:3, 0:1).

Objectives of the sub-tasks: `button` get within 5 cm of the start room's button; `doors` open the doors;
`other-room` reach the other room; `clean` none (spots cleaned count).  `single_room` builds the "Clean"
primitive's arena: one room with no door, the robot near its centre.
"""

from __future__ import annotations

import numpy as np

from hevo.sim.world import (
    REGION_GOAL,
    REGION_NEUTRAL,
    ROBOT_RADIUS,
    SampleBuilder,
    sensor_personality,
)

WALL = 0.05
CORRIDOR_HALF_LENGTH = 0.2
CORRIDOR_WIDTH = 0.18
BUTTON_OFFSET = 0.1  # from the door's edge along the wall
DUST_MARGIN = 0.05  # hevo 0.1's: a spot at least this far from the walls
# JBotEvolver's: TwoRoomsEnvironment draws a spot 0.2 m inside the lines its 0.1 m walls are centred on, so
# 0.15 m from their faces (d9539d0 TwoRoomsEnvironment.update)
JBOT_DUST_MARGIN = 0.15
# and puts the robot as far in (TwoRoomsEnvironment.placeRobots); hevo 0.1 let its body come within 2 cm of a wall
JBOT_START_MARGIN = 0.15
GRID = 0.05  # region cells
PATTERNS = ((1, 0), (3, 1), (1, 1), (1, 3), (0, 1))


def _room_walls(x0: float, y0: float, side: float, gap_side: str | None, half_gap: float) -> list:
    """The four walls around interior [x0, x0 + side] x [y0, y0 + side], with a gap in the `gap_side` wall."""
    t = WALL
    x1, y1 = x0 + side, y0 + side
    out = [(x0 - t, y0 - t, x1 + t, y0), (x0 - t, y1, x1 + t, y1 + t)]
    for side_name, (a, b) in (("left", (x0 - t, x0)), ("right", (x1, x1 + t))):
        if gap_side == side_name:
            out += [(a, y0 - t, b, -half_gap), (a, half_gap, b, y1 + t)]
        else:
            out.append((a, y0 - t, b, y1 + t))
    return out


def add_rooms_sample(
    b: SampleBuilder,
    rng: np.random.Generator,
    *,
    cfg: int,
    n_ir_rows: int,
    objective: str,
    steps: int,
    side: tuple[float, float] = (0.8, 1.2),
    dust_period: int = 100,
    single_room: bool = False,
    dust_margin: float = DUST_MARGIN,
    start_margin: float = ROBOT_RADIUS + 0.02,
) -> None:
    """One sample; `cfg` 0 draws the dust rate p at random, cfg k >= 1 uses the fixed rate PATTERNS[k - 1]; the
    spots at least `dust_margin` from the walls, the robot's centre `start_margin` (Clean's: near the centre)."""
    half = CORRIDOR_WIDTH / 2
    c = CORRIDOR_HALF_LENGTH
    a_side, b_side = rng.uniform(*side, size=2)
    span = half + BUTTON_OFFSET + 0.15  # the door, its button and some wall must fit on the joined walls
    ya0 = rng.uniform(span - a_side, -span)
    yb0 = rng.uniform(span - b_side, -span)
    room_a = (-c - a_side, ya0, -c, ya0 + a_side)
    room_b = (c, yb0, c + b_side, yb0 + b_side)
    if single_room:
        rects = _room_walls(room_a[0], ya0, a_side, None, half)
        doors = [False] * len(rects)
        rooms = [room_a, room_a]
        buttons = np.zeros((0, 2))
    else:
        rects = _room_walls(room_a[0], ya0, a_side, "right", half) + _room_walls(c, yb0, b_side, "left", half)
        rects += [(-c + WALL, half, c - WALL, half + WALL), (-c + WALL, -half - WALL, c - WALL, -half)]
        doors = [False] * len(rects) + [True, True]
        rects += [(-c, -half, -c + WALL, half), (c - WALL, -half, c, half)]
        rooms = [room_a, room_b]
        buttons = np.array([(-c, -half - BUTTON_OFFSET), (c, half + BUTTON_OFFSET)])
    start_room = 0 if single_room else int(rng.integers(2))
    other = 1 - start_room
    r = rooms[start_room]
    clear = start_margin
    if single_room:
        cx, cy = (r[0] + r[2]) / 2, (r[1] + r[3]) / 2
        sx, sy = cx + rng.uniform(-0.1, 0.1), cy + rng.uniform(-0.1, 0.1)
    else:
        sx, sy = rng.uniform(r[0] + clear, r[2] - clear), rng.uniform(r[1] + clear, r[3] - clear)
    heading = rng.uniform(-np.pi, np.pi)
    # dust: one event per period; the room of each from p or from the fixed pattern
    n_events = steps // dust_period + 1
    p = rng.uniform()
    events = np.empty((n_events, 2))
    for k in range(n_events):
        if cfg == 0:
            room = start_room if rng.uniform() < p else other
        else:
            na, nb = PATTERNS[cfg - 1]
            room = start_room if (k % (na + nb)) < na else other
        rr = rooms[room]
        events[k] = (
            rng.uniform(rr[0] + dust_margin, rr[2] - dust_margin),
            rng.uniform(rr[1] + dust_margin, rr[3] - dust_margin),
        )
    events_out = events if objective == "clean" else None
    # objective -> goal
    goal_radius, goal_on_doors = 0.0, False
    x_lo, x_hi = room_a[0] - WALL, (room_b[2] if not single_room else room_a[2]) + WALL
    y_lo = min(room_a[1], room_b[1]) - WALL
    y_hi = max(room_a[3], room_b[3]) + WALL
    labels = np.array([[REGION_NEUTRAL]], dtype=np.int8)
    geom = (x_lo - 1.0, y_lo - 1.0, x_hi - x_lo + 2.0, y_hi - y_lo + 2.0)
    if objective in ("button", "doors"):
        waypoint = tuple(buttons[start_room])
        goal_radius = 0.05 if objective == "button" else 0.0
        goal_on_doors = objective == "doors"
    elif objective == "other-room":
        waypoint = (c, 0.0) if start_room == 0 else (-c, 0.0)
        nx = int(np.ceil((x_hi - x_lo) / GRID))
        ny = int(np.ceil((y_hi - y_lo) / GRID))
        labels = np.full((ny, nx), REGION_NEUTRAL, dtype=np.int8)
        ro = rooms[other]
        xs = x_lo + (np.arange(nx) + 0.5) * GRID
        ys = y_lo + (np.arange(ny) + 0.5) * GRID
        inside = (ys[:, None] >= ro[1]) & (ys[:, None] <= ro[3]) & (xs[None, :] >= ro[0]) & (xs[None, :] <= ro[2])
        labels[inside] = REGION_GOAL
        geom = (x_lo, y_lo, GRID, GRID)
    elif objective == "clean":
        waypoint = ((r[0] + r[2]) / 2, (r[1] + r[3]) / 2)
    else:
        raise ValueError(f"unknown objective {objective!r}")
    rows, offs = sensor_personality(rng, n_ir_rows)
    b.add(
        rects=np.array(rects, dtype=np.float64),
        rect_door=np.array(doors, dtype=bool),
        start=(sx, sy, heading),
        goal=waypoint,
        goal_dist=max(float(np.hypot(waypoint[0] - sx, waypoint[1] - sy)), 1e-6),
        region_geom=geom,
        region_labels=labels,
        region_outside=REGION_NEUTRAL,
        areas=np.array(rooms),
        dust_events=events_out,
        buttons=buttons,
        goal_radius=goal_radius,
        goal_on_doors=goal_on_doors,
        ir_rows=rows,
        ir_offsets=offs,
        seed=int(rng.integers(0, 2**63)),
        cfg=cfg,
    )
