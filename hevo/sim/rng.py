"""A tiny generator for the kernels: splitmix64 state in a one-element uint64 array.

Each episode owns its state, seeded from its sample's seed, so an episode's noise never depends on which
thread runs it or on how many threads there are (DESIGN.md: determinism).  Normals come from Marsaglia and
Tsang's ziggurat (J. Stat. Softw. 5(8), 2000) with 128 layers: one 64-bit draw, a table look-up and a compare on
98.8 % of calls, exact N(0, 1) everywhere.  The layer index and the value take separate bits of the draw (the
published version reuses the value's low bits as the index, a correlation Doornik 2005 points out).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hevo.sim.jitopts import FASTMATH

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_INV53 = 1.0 / 9007199254740992.0  # 2**-53

_R = 3.442619855899  # where the base layer's tail starts
_V = 9.91256303526217e-3  # the area of each layer


def _ziggurat_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """kn: acceptance thresholds of |31-bit value|; wn: value scale per layer; fn: the density at each edge."""
    m = 2147483648.0  # 2**31
    kn = np.zeros(128, dtype=np.int64)
    wn = np.zeros(128)
    fn = np.zeros(128)
    d = t = _R
    q = _V / np.exp(-0.5 * d * d)
    kn[0] = int(d / q * m)
    wn[0] = q / m
    wn[127] = d / m
    fn[0] = 1.0
    fn[127] = np.exp(-0.5 * d * d)
    for i in range(126, 0, -1):
        d = np.sqrt(-2.0 * np.log(_V / d + np.exp(-0.5 * d * d)))
        kn[i + 1] = int(d / t * m)
        t = d
        fn[i] = np.exp(-0.5 * d * d)
        wn[i] = d / m
    return kn, wn, fn


_KN, _WN, _FN = _ziggurat_tables()


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def next_u64(state: np.ndarray) -> np.uint64:
    state[0] += _GOLDEN
    z = state[0]
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def uniform(state: np.ndarray) -> float:
    """U[0, 1) with 53 random bits."""
    return float(next_u64(state) >> np.uint64(11)) * _INV53


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _layer(state: np.ndarray) -> tuple[np.int64, np.int64]:
    """A signed 32-bit value (the draw's high half) and a layer index (its low 7 bits)."""
    u = next_u64(state)
    hz = np.int64(u >> np.uint64(32))
    if hz >= 2147483648:
        hz -= 4294967296
    return hz, np.int64(u & np.uint64(127))


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _normal_slow(state: np.ndarray, hz: np.int64, iz: np.int64) -> float:
    """The ziggurat's rare path: the wedge of layer iz, or the tail beyond _R for the base layer."""
    while True:
        x = hz * _WN[iz]
        if iz == 0:  # Marsaglia's tail method
            while True:
                xt = -np.log(1.0 - uniform(state)) / _R
                yt = -np.log(1.0 - uniform(state))
                if yt + yt >= xt * xt:
                    break
            return _R + xt if hz > 0 else -_R - xt
        if _FN[iz] + uniform(state) * (_FN[iz - 1] - _FN[iz]) < np.exp(-0.5 * x * x):
            return x
        hz, iz = _layer(state)
        if abs(hz) < _KN[iz]:
            return hz * _WN[iz]


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def normal(state: np.ndarray) -> float:
    """N(0, 1)."""
    hz, iz = _layer(state)
    if abs(hz) < _KN[iz]:
        return hz * _WN[iz]
    return _normal_slow(state, hz, iz)
