"""Arena geometry: axis-aligned wall rectangles, the broad-phase grid, ray casts and push-out collisions.

Every arena is a set of axis-aligned rectangles [x0, y0, x1, y1] (walls and boxes).  A batch of samples packs
them as CSR (`rect_start[s]:rect_start[s+1]`).  The broad phase is a uniform grid per sample in which each
rectangle is listed in every cell its bounding box *expanded by the sensing reach* touches: a robot then looks
up the one cell under its centre and gets every rectangle any of its rays or its body could touch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from hevo.sim.jitopts import FASTMATH, fmax, fmin

GRID_CELL = 0.1  # m


@dataclass(frozen=True)
class Grid:
    """Per-sample broad-phase grids, all samples packed together."""

    origin: np.ndarray  # (S, 2) float64
    shape: np.ndarray  # (S, 2) int64: nx, ny
    cell_base: np.ndarray  # (S,) int64: index of the sample's first cell in cell_start
    cell_start: np.ndarray  # (total_cells + 1,) int64
    items: np.ndarray  # (n,) int64: rectangle indices (global)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH)
def _build_grid(rects, rect_start, cell, pad):
    s_count = rect_start.shape[0] - 1
    origin = np.zeros((s_count, 2))
    shape = np.zeros((s_count, 2), dtype=np.int64)
    cell_base = np.zeros(s_count, dtype=np.int64)
    total = 0
    for s in range(s_count):
        lo_x, lo_y, hi_x, hi_y = 1e300, 1e300, -1e300, -1e300
        for r in range(rect_start[s], rect_start[s + 1]):
            lo_x = fmin(lo_x, rects[r, 0])
            lo_y = fmin(lo_y, rects[r, 1])
            hi_x = fmax(hi_x, rects[r, 2])
            hi_y = fmax(hi_y, rects[r, 3])
        if lo_x > hi_x:  # no rectangles
            lo_x, lo_y, hi_x, hi_y = 0.0, 0.0, 0.0, 0.0
        origin[s, 0] = lo_x - pad
        origin[s, 1] = lo_y - pad
        shape[s, 0] = int(np.ceil((hi_x - lo_x + 2 * pad) / cell)) + 1
        shape[s, 1] = int(np.ceil((hi_y - lo_y + 2 * pad) / cell)) + 1
        cell_base[s] = total
        total += shape[s, 0] * shape[s, 1]
    counts = np.zeros(total + 1, dtype=np.int64)
    for pass_ in range(2):
        if pass_ == 1:
            for i in range(total):
                counts[i + 1] += counts[i]
            fill = counts[:-1].copy()
            items = np.empty(counts[total], dtype=np.int64)
        for s in range(s_count):
            nx, ny = shape[s, 0], shape[s, 1]
            for r in range(rect_start[s], rect_start[s + 1]):
                i0 = fmax(0, int(np.floor((rects[r, 0] - pad - origin[s, 0]) / cell)))
                j0 = fmax(0, int(np.floor((rects[r, 1] - pad - origin[s, 1]) / cell)))
                i1 = fmin(nx - 1, int(np.floor((rects[r, 2] + pad - origin[s, 0]) / cell)))
                j1 = fmin(ny - 1, int(np.floor((rects[r, 3] + pad - origin[s, 1]) / cell)))
                for j in range(j0, j1 + 1):
                    for i in range(i0, i1 + 1):
                        c = cell_base[s] + j * nx + i
                        if pass_ == 0:
                            counts[c + 1] += 1
                        else:
                            items[fill[c]] = r
                            fill[c] += 1
    return origin, shape, cell_base, counts, items


def build_grid(rects: np.ndarray, rect_start: np.ndarray, pad: float, cell: float = GRID_CELL) -> Grid:
    """Grid whose cell under a point lists every rectangle within `pad` (in L-inf) of that point."""
    origin, shape, base, start, items = _build_grid(
        np.ascontiguousarray(rects, dtype=np.float64),
        np.ascontiguousarray(rect_start, dtype=np.int64),
        cell,
        pad,
    )
    return Grid(origin, shape, base, start, items)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def grid_cell(origin, shape, cell_base, s, x, y, cell):
    """Index into `cell_start` of the cell under (x, y) in sample s, or -1 outside the grid."""
    i = int(np.floor((x - origin[s, 0]) / cell))
    j = int(np.floor((y - origin[s, 1]) / cell))
    if i < 0 or j < 0 or i >= shape[s, 0] or j >= shape[s, 1]:
        return -1
    return cell_base[s] + j * shape[s, 0] + i


MISS = 1e300  # what a ray that hits nothing reads as its distance


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def inverse(d: float) -> float:
    """1 / d for a ray direction component, a huge finite value for 0 so the slab test needs no branch."""
    return 1.0 / d if d != 0.0 else 1e300


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def ray_rect(ox, oy, dx, dy, idx, idy, length, x0, y0, x1, y1, min_cos):
    """Distance along the unit ray (dx, dy) to rectangle [x0,y0,x1,y1], or MISS if it misses within `length`;
    (idx, idy) are `inverse(dx)`, `inverse(dy)`, computed once per ray.

    A hit whose angle of incidence to the entered face's normal is 45 degrees or more (|cos| < min_cos) is
    ignored, as in JBotEvolver's EpuckIRSensor.  A ray starting inside the rectangle hits at distance 0.  No
    branches and no array reads: the caller's loop over rays vectorises (slab test, entering face = the later
    of the two slabs' entries, ties to the x face).
    """
    ta = (x0 - ox) * idx
    tb = (x1 - ox) * idx
    txn = fmin(ta, tb)
    txx = fmax(ta, tb)
    ta = (y0 - oy) * idy
    tb = (y1 - oy) * idy
    tyn = fmin(ta, tb)
    tyx = fmax(ta, tb)
    y_face = tyn > txn
    t_enter = tyn if y_face else txn
    enter_cos = abs(dy) if y_face else abs(dx)
    t_exit = fmin(txx, tyx)
    hit = (t_enter <= t_exit) & (t_enter >= 0.0) & (t_enter <= length) & (enter_cos >= min_cos)
    inside = (ox >= x0) & (ox <= x1) & (oy >= y0) & (oy <= y1)
    return 0.0 if inside else (t_enter if hit else MISS)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def push_out(x, y, radius, x0, y0, x1, y1):
    """Move a disc out of a rectangle. Returns (x, y, touched)."""
    cx = fmin(fmax(x, x0), x1)
    cy = fmin(fmax(y, y0), y1)
    ddx = x - cx
    ddy = y - cy
    d2 = ddx * ddx + ddy * ddy
    if d2 >= radius * radius:
        return x, y, False
    if d2 > 1e-18:
        d = np.sqrt(d2)
        k = (radius - d) / d
        return x + ddx * k, y + ddy * k, True
    # centre inside the rectangle: leave through the nearest face
    left = x - x0
    right = x1 - x
    down = y - y0
    up = y1 - y
    m = fmin(fmin(fmin(left, right), down), up)
    if m == left:
        return x0 - radius, y, True
    if m == right:
        return x1 + radius, y, True
    if m == down:
        return x, y0 - radius, True
    return x, y1 + radius, True
