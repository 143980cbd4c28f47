"""The CTRNN of the paper and its genome codec, as JBotEvolver ran them (docs/controller.md).

Inputs feed a fully recurrent hidden layer (self-connections included); the hidden layer feeds the outputs.
Gene order: Win (i*A+j), Whh (i*B+j), hidden biases, taus, Who (i*B+j), output biases.

`jbot_compat=True` reproduces JBotEvolver's output quirk: the output accumulator is never zeroed, so what
ran was o(t) = sigma(o(t-1) + sum + bias).  `False` gives the textbook o(t) = sigma(sum + bias).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from hevo.sim.jitopts import FASTMATH
from hevo.sim.jitopts import unsigned as _u

GENE_MIN = -10.0
GENE_MAX = 10.0
EULER_STEP = 0.2


@dataclass(frozen=True)
class Layout:
    """Sizes of one CTRNN: A inputs, B hidden, C outputs."""

    inputs: int
    hidden: int
    outputs: int

    @property
    def genome_length(self) -> int:
        a, b, c = self.inputs, self.hidden, self.outputs
        return (a + 1) * b + b * b + (b + 1) * c + b

    def decode(self, genome: np.ndarray) -> dict[str, np.ndarray]:
        """Named parameter blocks (views) of one genome, taus mapped to time constants."""
        a, b, c = self.inputs, self.hidden, self.outputs
        g = np.asarray(genome, dtype=np.float64)
        if g.shape != (self.genome_length,):
            raise ValueError(f"genome has {g.shape} genes, layout {a}-{b}-{c} needs {self.genome_length}")
        o = np.cumsum([0, a * b, b * b, b, b, b * c, c])
        return {
            "w_in": g[o[0] : o[1]].reshape(b, a),
            "w_hh": g[o[1] : o[2]].reshape(b, b),
            "b_h": g[o[2] : o[3]],
            "tau": tau_from_gene(g[o[3] : o[4]]),
            "w_out": g[o[4] : o[5]].reshape(c, b),
            "b_out": g[o[5] : o[6]],
        }


def tau_from_gene(g: np.ndarray | float) -> np.ndarray | float:
    """tau = 10^(-1 + 2.5 (g + 10) / 20), so genes in [-10, 10] give tau in [0.1, 31.6]."""
    return 10.0 ** (-1.0 + 2.5 * (np.asarray(g) + 10.0) / 20.0)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def sigmoid(x: float) -> float:
    return 1.0 / (1.0 + np.exp(-x))


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def ctrnn_reset(params, p0, fs, f, a, b, c, keep_outputs):
    """State to zero; rate = 0.2/tau per hidden neuron; z = sigma(y + b_h) of the current state.

    The genome is params[p0:], the state fs[f : f + 3B + C]: rate, y, z, o (see ctrnn_step).
    `keep_outputs`: the output accumulators keep their values, as JBotEvolver's CTRNNMultilayer.reset() zeroes
    only the hidden states (a re-selected child under jbot_compat; a sample always starts from zero)."""
    hb = p0 + a * b + b * b
    for i in range(b):
        tau = 10.0 ** (-1.0 + 2.5 * (params[_u(hb + b + i)] + 10.0) / 20.0)
        fs[_u(f + i)] = EULER_STEP / tau
        fs[_u(f + b + i)] = 0.0
        fs[_u(f + 2 * b + i)] = sigmoid(params[_u(hb + i)])
    if not keep_outputs:
        for k in range(c):
            fs[_u(f + 3 * b + k)] = 0.0


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def ctrnn_step(params, p0, fs, f, inputs, a, b, c, jbot_compat):
    """One Euler step of 0.2: hidden deltas from the old states, then outputs from the new ones.

    The genome is params[p0:] and the state fs[f:]: the rates 0.2/tau, the hidden states y, z = sigma(y + b_h)
    (carried between steps, so each step evaluates the hidden sigmoids once) and the output accumulators o,
    B, B, B and C values.  Offsets rather than slices because each slice costs two atomic reference counts,
    and unsigned indices because a signed one is wrapped round when negative, which turns the vectorised
    loops into gathers (docs/simulator.md, "Where a step goes").
    """
    whh = p0 + a * b
    hb = whh + b * b
    who = hb + 2 * b
    ob = who + c * b
    y, z, o = f + b, f + 2 * b, f + 3 * b
    for i in range(b):
        acc = -fs[_u(y + i)]
        base = p0 + i * a
        for j in range(a):
            acc += params[_u(base + j)] * inputs[_u(j)]
        base = whh + i * b
        for j in range(b):
            acc += params[_u(base + j)] * fs[_u(z + j)]
        fs[_u(y + i)] += fs[_u(f + i)] * acc
    for i in range(b):
        fs[_u(z + i)] = sigmoid(fs[_u(y + i)] + params[_u(hb + i)])
    for k in range(c):
        acc = params[_u(ob + k)]
        if jbot_compat:
            acc += fs[_u(o + k)]
        base = who + k * b
        for j in range(b):
            acc += params[_u(base + j)] * fs[_u(z + j)]
        fs[_u(o + k)] = sigmoid(acc)


class CTRNN:
    """One network stepped from Python (tests, the off-board runner); the kernels call the njit functions."""

    def __init__(self, layout: Layout, genome: np.ndarray, jbot_compat: bool = True):
        if len(genome) != layout.genome_length:
            raise ValueError(f"genome has {len(genome)} genes, layout needs {layout.genome_length}")
        self.layout = layout
        self.genome = np.ascontiguousarray(genome, dtype=np.float64)
        self.jbot_compat = jbot_compat
        b, c = layout.hidden, layout.outputs
        self.state = np.zeros(3 * b + c)  # rate, y, z, o: the kernels' layout (ctrnn_step)
        self.rate, self.y, self.z = (self.state[k * b : (k + 1) * b] for k in range(3))
        self.o = self.state[3 * b :]
        self.reset()

    def reset(self) -> None:
        lo = self.layout
        ctrnn_reset(self.genome, 0, self.state, 0, lo.inputs, lo.hidden, lo.outputs, False)

    def step(self, inputs: np.ndarray) -> np.ndarray:
        lo = self.layout
        x = np.ascontiguousarray(inputs, dtype=np.float64)
        ctrnn_step(self.genome, 0, self.state, 0, x, lo.inputs, lo.hidden, lo.outputs, self.jbot_compat)
        return self.o.copy()
