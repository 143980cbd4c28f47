"""Property tests of the geometric and sensor-table primitives the kernel is built from."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hevo.sim.geometry import MISS, inverse, push_out, ray_rect
from hevo.sim.tables import default_ir_table, raw_to_input

coord = st.floats(-1.0, 1.0, allow_nan=False)
size = st.floats(0.01, 0.5, allow_nan=False)
angle = st.floats(-np.pi, np.pi, allow_nan=False)


@settings(deadline=None)
@given(st.floats(0.0, 5000.0, allow_nan=False))
def test_raw_to_input_is_in_unit_range(raw):
    tab = default_ir_table()
    v = raw_to_input(tab.distances_cm, tab.avg, raw)
    assert 0.0 <= v <= 1.0


def test_raw_to_input_inverts_the_avg_row_at_its_points():
    tab = default_ir_table()
    for d, raw in zip(tab.distances_cm[:-2], tab.avg[:-2], strict=True):
        assert np.isclose(raw_to_input(tab.distances_cm, tab.avg, raw), 1 - d / 12)


@settings(max_examples=300, deadline=None)
@given(coord, coord, angle, coord, coord, size, size)
def test_ray_hits_agree_with_marching(ox, oy, a, x0, y0, w, h):
    dx, dy = np.cos(a), np.sin(a)
    x1, y1 = x0 + w, y0 + h
    t = ray_rect(ox, oy, dx, dy, inverse(dx), inverse(dy), 0.14, x0, y0, x1, y1, 0.0)  # no incidence cut-off
    ts = np.linspace(0, 0.14, 2001)
    inside = (ox + ts * dx >= x0) & (ox + ts * dx <= x1) & (oy + ts * dy >= y0) & (oy + ts * dy <= y1)
    px, py = ox + ts * dx, oy + ts * dy
    strictly = (px > x0 + 1e-9) & (px < x1 - 1e-9) & (py > y0 + 1e-9) & (py < y1 - 1e-9)
    if t == MISS:
        assert not strictly[1:-1].any()  # a ray along an edge may touch it without entering
    else:
        first = ts[np.argmax(inside)] if inside.any() else None
        if first is not None:
            assert abs(first - t) <= 0.14 / 2000 + 1e-12


@settings(deadline=None)
@given(coord, coord, coord, coord, size, size)
def test_push_out_leaves_the_disc_outside(x, y, x0, y0, w, h):
    r = 0.0375
    nx, ny, touched = push_out(x, y, r, x0, y0, x0 + w, y0 + h)
    cx, cy = min(max(nx, x0), x0 + w), min(max(ny, y0), y0 + h)
    assert np.hypot(nx - cx, ny - cy) >= r - 1e-9
    if not touched:
        assert (nx, ny) == (x, y)
