"""The "Exit Room" arena (paper §5.2.1): a rectangular room with 2-3 boxes and one narrow exit.

Under JBotEvolver's rules the robot starts near the room's centre, as ClutteredMazeEnvironment puts it (d9539d0:
the centre + U(-0.05, 0.05) m in x and y, the `randomizex`/`randomizey` of every one of the authors' configs,
widened by 0.1 m every 10 tries while it would touch a box) and as the paper's f_exit_room and its best
controller assume ("moves away from the center of the room", §5.2.1); its heading is uniform.  hevo 0.1 drew
the start anywhere in the room.
"""

from __future__ import annotations

import numpy as np

from hevo.sim.world import REGION_GOAL, REGION_NEUTRAL, ROBOT_RADIUS, SampleBuilder, sensor_personality

WALL = 0.1


START_JITTER = 0.05  # m: JBotEvolver's randomizex / randomizey
START_WIDEN = 0.1  # m, every START_TRIES tries (ClutteredMazeEnvironment.setup)
START_TRIES = 10


def centre_start(
    rng: np.random.Generator, cx: float, cy: float, boxes: list[tuple[float, float, float, float]], clear: float
) -> tuple[float, float]:
    """A start near (cx, cy) clear of the boxes, as ClutteredMazeEnvironment.setup draws it."""
    r = START_JITTER
    for k in range(1, 1001):
        x, y = cx + rng.uniform(-r, r), cy + rng.uniform(-r, r)
        if not any(_overlaps((x, y, x, y), o, clear) for o in boxes):
            break
        if k % START_TRIES == 0:
            r += START_WIDEN
    return x, y


def _overlaps(a: tuple[float, float, float, float], b: tuple[float, float, float, float], gap: float) -> bool:
    return not (a[2] + gap <= b[0] or b[2] + gap <= a[0] or a[3] + gap <= b[1] or b[3] + gap <= a[1])


def add_room_sample(
    b: SampleBuilder,
    rng: np.random.Generator,
    *,
    cfg: int,
    n_ir_rows: int,
    side: tuple[float, float],
    box_side: tuple[float, float],
    exit_width: float,
    three_boxes_above: float,
    start_at_centre: bool = True,
) -> None:
    """Randomise one room: sides U(side), an exit in a random wall, boxes, and a free start pose, near the
    centre (`start_at_centre`, D then from the start) or anywhere (hevo 0.1, D from the centre), its heading
    uniform.  Two boxes in rooms whose mean side is below `three_boxes_above`, three otherwise ("depending on
    its size")."""
    w, h = rng.uniform(*side, size=2)
    hw, hh = w / 2, h / 2
    wall_id = int(rng.integers(4))  # 0 bottom, 1 right, 2 top, 3 left
    length = w if wall_id in (0, 2) else h
    margin = 0.1 + exit_width / 2
    u = rng.uniform(-length / 2 + margin, length / 2 - margin)
    e0, e1 = u - exit_width / 2, u + exit_width / 2
    t = WALL
    full = {
        0: (-hw - t, -hh - t, hw + t, -hh),
        2: (-hw - t, hh, hw + t, hh + t),
        1: (hw, -hh - t, hw + t, hh + t),
        3: (-hw - t, -hh - t, -hw, hh + t),
    }
    rects = [r for k, r in full.items() if k != wall_id]
    x0, y0, x1, y1 = full[wall_id]
    if wall_id in (0, 2):
        rects += [(x0, y0, e0, y1), (e1, y0, x1, y1)]
        exit_pt = (u, -hh if wall_id == 0 else hh)
    else:
        rects += [(x0, y0, x1, e0), (x0, e1, x1, y1)]
        exit_pt = (hw if wall_id == 1 else -hw, u)
    n_boxes = 3 if (w + h) / 2 >= three_boxes_above else 2
    boxes: list[tuple[float, float, float, float]] = []
    exit_zone = (exit_pt[0] - 0.2, exit_pt[1] - 0.2, exit_pt[0] + 0.2, exit_pt[1] + 0.2)
    for _ in range(200):
        if len(boxes) == n_boxes:
            break
        bw, bh = rng.uniform(*box_side, size=2)
        cx = rng.uniform(-hw + 0.1 + bw / 2, hw - 0.1 - bw / 2)
        cy = rng.uniform(-hh + 0.1 + bh / 2, hh - 0.1 - bh / 2)
        box = (cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2)
        if _overlaps(box, exit_zone, 0.0) or any(_overlaps(box, o, 0.1) for o in boxes):
            continue
        boxes.append(box)
    clear = ROBOT_RADIUS + 0.02
    if start_at_centre:
        sx, sy = centre_start(rng, 0.0, 0.0, boxes, clear)
    else:
        for _ in range(1000):
            sx = rng.uniform(-hw + clear, hw - clear)
            sy = rng.uniform(-hh + clear, hh - clear)
            if not any(_overlaps((sx, sy, sx, sy), o, clear) for o in boxes):
                break
    heading = rng.uniform(-np.pi, np.pi)
    rows, offs = sensor_personality(rng, n_ir_rows)
    b.add(
        rects=np.array(rects + boxes, dtype=np.float64),
        start=(sx, sy, heading),
        goal=exit_pt,
        # D: from the start (ClutteredMazeEvaluationFunction:105), under hevo 0.1 from the centre (the paper's text)
        goal_dist=float(np.hypot(exit_pt[0] - sx, exit_pt[1] - sy) if start_at_centre else np.hypot(*exit_pt)),
        # one cell = the room and its walls: the exit is found once the robot is through the doorway
        region_geom=(-hw - t, -hh - t, w + 2 * t, h + 2 * t),
        region_labels=np.array([[REGION_NEUTRAL]], dtype=np.int8),
        region_outside=REGION_GOAL,
        ir_rows=rows,
        ir_offsets=offs,
        seed=int(rng.integers(0, 2**63)),
        cfg=cfg,
    )
