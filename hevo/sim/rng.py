"""A tiny generator for the kernels: splitmix64 state in a one-element uint64 array.

Each episode owns its state, seeded from its sample's seed, so an episode's noise never depends on which
thread runs it or on how many threads there are (DESIGN.md: determinism).  Normals come in pairs from the
polar method; the spare is kept in a two-element float64 array `spare` = [has_spare, value].
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hevo.sim.jitopts import FASTMATH

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_INV53 = 1.0 / 9007199254740992.0  # 2**-53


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


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH)
def normal(state: np.ndarray, spare: np.ndarray) -> float:
    """N(0, 1) by Marsaglia's polar method, two per accepted pair."""
    if spare[0] != 0.0:
        spare[0] = 0.0
        return spare[1]
    while True:
        u = 2.0 * uniform(state) - 1.0
        v = 2.0 * uniform(state) - 1.0
        s = u * u + v * v
        if 0.0 < s < 1.0:
            break
    m = np.sqrt(-2.0 * np.log(s) / s)
    spare[0] = 1.0
    spare[1] = v * m
    return u * m
