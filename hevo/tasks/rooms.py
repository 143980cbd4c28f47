"""The two-rooms cleaning arena (paper §7, Fig. 7): two square rooms joined by a corridor behind two doors.

Rooms A (left) and B (right) are square, sides U(0.8, 1.2) m, joined by a corridor from A's right wall to B's
left wall; under `rules: jbotevolver` laid out as JBotEvolver's TwoRoomsEnvironment (`jbot_arena`), under
`hevo-0.1` as the paper's real arena (`_paper_arena`).  Both doors close the corridor until a button is pushed;
a button is on the wall to the right of each door as seen from inside the room.  Dust spots appear every 10 s,
each in the room where the robot started with probability p (U(0, 1) per sample), at most 5 at a time; their places are
drawn when the sample is built, so every genome meets the same spots (common random numbers).  Post-evaluation
uses the paper's fixed rates instead (start room : other room = 1:0, 3:1, 1:1, 1:3, 0:1).

Objectives of the sub-tasks: `button` the body within 5 cm of the start room's button (its face); `doors` open
the doors; `other-room` reach the other room; `clean` none (spots cleaned count).  `single_room` builds the "Clean"
primitive's arena: one room with no door, the robot near its centre.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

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
# JBotEvolver's arena (d9539d0 TwoRoomsEnvironment.createRoom): wall thickness, the corridor's width between its
# walls' faces, the buttons' distance from the corridor's axis
JBOT_WALL = 0.1
JBOT_CORRIDOR = 0.2
JBOT_BUTTON = 0.25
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


class Arena(NamedTuple):
    """One sample's two-rooms geometry: walls (doors flagged), room interiors, the buttons where their sensors
    and the push button measure from, the points on the rooms' sides that Move to Button and Open Door aim at,
    and each room's end of the corridor."""

    rects: list
    doors: list
    rooms: list
    buttons: np.ndarray
    targets: np.ndarray
    ends: np.ndarray


def _paper_arena(rng: np.random.Generator, side: tuple[float, float], single_room: bool) -> Arena:
    """The paper's real set-up (§7.2): a 0.4 m x 0.18 m corridor, each room drawn and placed at its own height."""
    half = CORRIDOR_WIDTH / 2
    c = CORRIDOR_HALF_LENGTH
    a_side, b_side = rng.uniform(*side, size=2)
    span = half + BUTTON_OFFSET + 0.15  # the door, its button and some wall must fit on the joined walls
    ya0 = rng.uniform(span - a_side, -span)
    yb0 = rng.uniform(span - b_side, -span)
    room_a = (-c - a_side, ya0, -c, ya0 + a_side)
    room_b = (c, yb0, c + b_side, yb0 + b_side)
    ends = np.array([(-c, 0.0), (c, 0.0)])
    if single_room:
        rects = _room_walls(room_a[0], ya0, a_side, None, half)
        return Arena(rects, [False] * len(rects), [room_a, room_a], np.zeros((0, 2)), np.zeros((0, 2)), ends)
    rects = _room_walls(room_a[0], ya0, a_side, "right", half) + _room_walls(c, yb0, b_side, "left", half)
    rects += [(-c + WALL, half, c - WALL, half + WALL), (-c + WALL, -half - WALL, c - WALL, -half)]
    doors = [False] * len(rects) + [True, True]
    rects += [(-c, -half, -c + WALL, half), (c - WALL, -half, c, half)]
    buttons = np.array([(-c, -half - BUTTON_OFFSET), (c, half + BUTTON_OFFSET)])
    return Arena(rects, doors, [room_a, room_b], buttons, buttons, ends)


def _jbot_arena(rng: np.random.Generator, side: tuple[float, float]) -> Arena:
    """JBotEvolver's arena with the room's side drawn from `side`, the doors' walls 0.4 + U(0, 0.2) m apart."""
    s = float(rng.uniform(*side))
    return jbot_arena(s, 0.4 + float(rng.uniform(0.0, 0.2)))


def jbot_arena(s: float, lc: float) -> Arena:
    """JBotEvolver's TwoRoomsEnvironment (d9539d0), where the paper's text is silent: walls 0.1 m thick centred on
    lines `s` apart, both rooms of one size and centred on the corridor's axis, each door in the middle of its
    wall; the doors' walls `lc` apart (centre to centre; `corridorwidth`), the corridor 0.2 m wide between its
    walls' faces; each button 0.25 m from the axis, in the wall's middle.  The rooms are square, as the paper's
    text has them (JBotEvolver draws their width and height apart)."""
    t, x0, x1 = JBOT_WALL / 2, lc / 2, lc / 2 + s  # the door wall's and the far wall's centre lines (x > 0)
    y1, h = s / 2, JBOT_CORRIDOR / 2
    right = [  # room B's walls; room A's are their mirror images in x = 0
        (x1 - t, -y1 - t, x1 + t, y1 + t, False),  # far wall
        (x0 - t, y1 - t, x1 + t, y1 + t, False),  # top and bottom walls
        (x0 - t, -y1 - t, x1 + t, -y1 + t, False),
        (x0 - t, h, x0 + t, y1 + t, False),  # the door's wall, open over the corridor's width
        (x0 - t, -y1 - t, x0 + t, -h, False),
        (x0 - t, -h, x0 + t, h, True),  # the door
    ]
    rects = [(-xb, ya, -xa, yb) for xa, ya, xb, yb, _ in right] + [r[:4] for r in right]
    doors = [r[4] for r in right] * 2
    rects += [(-x0 - t, h, x0 + t, h + JBOT_WALL), (-x0 - t, -h - JBOT_WALL, x0 + t, -h)]  # the corridor's walls
    doors += [False, False]
    rooms = [(-x1 + t, -y1 + t, -x0 - t, y1 - t), (x0 + t, -y1 + t, x1 - t, y1 - t)]
    buttons = np.array([(-x0, -JBOT_BUTTON), (x0, JBOT_BUTTON)])  # to the right of each door, seen from its room
    targets = np.array([(-x0 - t, -JBOT_BUTTON), (x0 + t, JBOT_BUTTON)])  # the buttons' faces
    ends = np.array([(-x0 - t, 0.0), (x0 + t, 0.0)])
    return Arena(rects, doors, rooms, buttons, targets, ends)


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
    arena: Literal["paper", "jbotevolver"] = "paper",
) -> None:
    """One sample; `cfg` 0 draws the dust rate p at random, cfg k >= 1 uses the fixed rate PATTERNS[k - 1]; the
    spots at least `dust_margin` from the walls, the robot's centre `start_margin` (Clean's: near the centre);
    `arena` the two rooms' geometry (Clean's single room is the paper's either way)."""
    jbot = arena == "jbotevolver" and not single_room
    geo = _jbot_arena(rng, side) if jbot else _paper_arena(rng, side, single_room)
    rects, doors, rooms, buttons = geo.rects, geo.doors, geo.rooms, geo.buttons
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
    x_lo, y_lo = np.min(rects, axis=0)[:2]
    x_hi, y_hi = np.max(rects, axis=0)[2:]
    labels = np.array([[REGION_NEUTRAL]], dtype=np.int8)
    geom = (x_lo - 1.0, y_lo - 1.0, x_hi - x_lo + 2.0, y_hi - y_lo + 2.0)
    if objective in ("button", "doors"):
        waypoint = tuple(geo.targets[start_room])
        goal_radius = 0.05 if objective == "button" else 0.0
        goal_on_doors = objective == "doors"
    elif objective == "other-room":
        waypoint = tuple(geo.ends[other])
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
