"""Property tests of the geometric and sensor-table primitives the kernel is built from."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hevo.sim.geometry import MISS, inverse, push_out, ray_rect
from hevo.sim.tables import default_ir_table, ir_raw, ir_raw_jbot, raw_to_input

coord = st.floats(-1.0, 1.0, allow_nan=False)
size = st.floats(0.01, 0.5, allow_nan=False)
angle = st.floats(-np.pi, np.pi, allow_nan=False)


@settings(deadline=None)
@given(st.floats(0.0, 5000.0, allow_nan=False))
def test_raw_to_input_is_in_unit_range(raw):
    tab = default_ir_table()
    v = raw_to_input(tab.distances_cm, tab.avg_coef, raw)
    assert 0.0 <= v <= 1.0


def test_raw_to_input_inverts_the_avg_row_at_its_points():
    tab = default_ir_table()
    for d, raw in zip(tab.distances_cm[:-2], tab.avg[:-2], strict=True):
        assert np.isclose(raw_to_input(tab.distances_cm, tab.avg_coef, raw), 1 - d / 12)


def test_the_conversions_stored_slopes_give_the_tables_linear_interpolation():
    """The compiled conversions multiply by each segment's stored slope (hevo/sim/tables.py); they must be the
    interpolation of the measured rows, as written with divisions, to rounding."""
    tab = default_ir_table()
    dist, avg = tab.distances_cm, tab.avg
    rng = np.random.default_rng(5)
    for d in np.concatenate([rng.uniform(0.0, 12.5, 2000), dist, np.nextafter(dist, 99.0)]):
        for r in (0, tab.ref.shape[0] - 1):
            ref, std = tab.ref[r], tab.std[r]
            i = min(max(int(np.searchsorted(dist, d)), 1), len(dist) - 1)  # the first distance at or beyond d
            f = min(max((d - dist[i - 1]) / (dist[i] - dist[i - 1]), 0.0), 1.0)
            want = ref[i - 1] + f * (ref[i] - ref[i - 1])
            sd = np.floor(std[i - 1] + f * (std[i] - std[i - 1]))
            assert ir_raw(dist, tab.row_coef, r, d, 0.7) == pytest.approx(want + 0.7 * sd, rel=1e-12, abs=1e-9)
            if 0.0 < d < dist[-1]:
                got = ir_raw_jbot(dist, tab.row_coef, r, d, 0.7)
                assert got == pytest.approx(want + 0.7 * np.floor(std[i]), rel=1e-12, abs=1e-9)
    for raw in np.concatenate([rng.uniform(avg[-1], avg[0], 4000), avg, np.nextafter(avg, 0.0)]):
        want = 0.0
        if raw >= avg[0]:
            want = 1.0
        elif raw > avg[-1]:
            for i in range(1, len(dist)):
                hi, lo = avg[i - 1], avg[i]
                if lo <= raw <= hi:
                    f = (hi - raw) / (hi - lo) if hi > lo else 0.0
                    want = max(1.0 - (dist[i - 1] + f * (dist[i] - dist[i - 1])) / dist[-1], 0.0)
                    break
        assert raw_to_input(dist, tab.avg_coef, raw) == pytest.approx(want, rel=1e-12, abs=1e-12)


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


def test_raw_to_input_never_falls_as_the_raw_value_rises():
    """hevo/sim/sensors.py converts only the 4 highest raw values of a sensor's 7 rays: the 4 highest inputs
    only if the conversion is monotone, checked densely and across every segment's ends.  At an end the two
    segments' formulas may round apart by one unit in the last place (1.1e-16 at 4 cm), so the reading can
    differ from converting all seven first by that much, and only when two rays straddle the end."""
    tab = default_ir_table()
    avg = tab.avg
    ends = np.concatenate([avg, np.nextafter(avg, 0.0), np.nextafter(avg, 1e9)])
    raws = np.sort(np.concatenate([np.linspace(-10.0, avg.max() + 100.0, 200_001), ends]))
    v = np.array([raw_to_input(tab.distances_cm, tab.avg_coef, r) for r in raws])
    assert np.diff(v).min() >= -2e-16


def test_the_kernels_fmin_fmax_select_as_the_builtin_min_max():
    """The kernels' inlined fmin/fmax replaced numba's builtin min/max (docs/simulator.md, Speed): the same
    select, so every value they pick, the sign of a zero and a NaN's place included, is the builtin's."""
    import math

    import numba

    from hevo.sim.jitopts import FASTMATH, fmax, fmin

    @numba.njit(fastmath=FASTMATH)
    def both(a, b):
        return fmin(a, b), min(a, b), fmax(a, b), max(a, b)

    vals = [-np.inf, -2.5, -1.0, -0.0, 0.0, 1e-300, 1.0, 3.0, np.inf, np.nan]
    for a in vals:
        for b in vals:
            got_min, want_min, got_max, want_max = both(a, b)
            for got, want in ((got_min, want_min), (got_max, want_max)):
                assert (math.isnan(got) and math.isnan(want)) or (
                    got == want and math.copysign(1, got) == math.copysign(1, want)
                ), (a, b, got, want)
    assert fmin(3, 2) == 2 and isinstance(fmin(3, 2), int)
    assert fmax(3, 2.5) == max(3, 2.5)
