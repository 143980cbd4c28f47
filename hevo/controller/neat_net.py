"""A NEAT network (Stanley & Miikkulainen 2002) as the batched kernels run it: neat-python's genome encoded
as a fixed-length vector, stepped as neat-python's RecurrentNetwork steps it (docs/controller.md).

NEAT grows the topology, so genomes differ in size; the kernels take one float vector of fixed length per
genome.  A node of `hidden` capacity and `max_links` links holds

    [E, L, E node records (slot, bias, response, number of incoming links), padding up to outputs + hidden
     records, L link records (source slot, weight) grouped by destination in record order, padding]

Slots: inputs 0..A-1, outputs A..A+C-1, hidden neurons A+C.. in the order of their neat-python keys.

Step, as neat-python's RecurrentNetwork.activate: every node with incoming links takes
sigma(bias + response * sum(value(source) * weight)) over the values of the *previous* step (the inputs being
this step's), sigma(x) = 1 / (1 + exp(-clamp(5 x, -60, 60))); a node without incoming links reads 0.  The
outputs are the output nodes' new values.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hevo.sim.jitopts import FASTMATH, fmax, fmin
from hevo.sim.jitopts import unsigned as _u

HEADER, NODE_RECORD, LINK_RECORD = 2, 4, 2


def vector_length(outputs: int, hidden: int, max_links: int) -> int:
    return HEADER + NODE_RECORD * (outputs + hidden) + LINK_RECORD * max_links


def state_length(inputs: int, outputs: int, hidden: int) -> int:
    """Per-episode floats: this step's and the previous step's value of every slot."""
    return 2 * (inputs + outputs + hidden)


def encode(genome, genome_config, hidden: int, max_links: int) -> np.ndarray | None:
    """The vector of a neat-python genome, or None when it grew beyond `hidden` neurons or `max_links` links.

    The same nodes and links, in the same order, as neat-python's RecurrentNetwork.create takes them."""
    from neat.graphs import required_for_output

    ins, outs = list(genome_config.input_keys), list(genome_config.output_keys)
    a, c = len(ins), len(outs)
    required = required_for_output(ins, outs, genome.connections)
    into: dict[int, list[tuple[int, float]]] = {}
    for cg in genome.connections.values():
        i, o = cg.key
        if cg.enabled and (o in required or i in required):
            into.setdefault(o, []).append((i, cg.weight))
    slot = {k: j for j, k in enumerate(ins)} | {k: a + j for j, k in enumerate(outs)}
    used = {k for k in into} | {i for links in into.values() for i, _ in links}
    hid = sorted(k for k in used if k not in slot)
    n_links = sum(len(v) for v in into.values())
    if len(hid) > hidden or n_links > max_links:
        return None
    slot |= {k: a + c + j for j, k in enumerate(hid)}
    v = np.zeros(vector_length(c, hidden, max_links))
    v[0], v[1] = len(into), n_links
    q = HEADER + NODE_RECORD * (c + hidden)
    for e, (key, links) in enumerate(into.items()):
        node = genome.nodes[key]
        v[HEADER + NODE_RECORD * e : HEADER + NODE_RECORD * (e + 1)] = (slot[key], node.bias, node.response, len(links))
        for i, w in links:
            v[q], v[q + 1] = slot[i], w
            q += LINK_RECORD
    return v


def empty_vector(outputs: int, hidden: int, max_links: int) -> np.ndarray:
    """A network without nodes or links: every output reads 0."""
    return np.zeros(vector_length(outputs, hidden, max_links))


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def neat_reset(fs, f, m):
    for i in range(m):
        fs[_u(f + i)] = 0.0


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def neat_step(params, p0, fs, f, inputs, a, c, h):
    """One activation of the network params[p0:]; fs[f:] holds the previous and the new slot values, A + C + H
    each, the outputs ending in the previous ones' [A : A + C].  Offsets, not slices: see ctrnn_step."""
    m = a + c + h
    new = f + m
    for i in range(a):
        fs[_u(f + i)] = inputs[_u(i)]
    n_eval = int(params[_u(p0)])
    q = p0 + HEADER + NODE_RECORD * (c + h)
    for e in range(n_eval):
        r = p0 + HEADER + NODE_RECORD * e
        s = 0.0
        for _ in range(int(params[_u(r + 3)])):
            s += fs[_u(f + int(params[_u(q)]))] * params[_u(q + 1)]
            q += LINK_RECORD
        z = fmin(fmax(5.0 * (params[_u(r + 1)] + params[_u(r + 2)] * s), -60.0), 60.0)
        fs[_u(new + int(params[_u(r)]))] = 1.0 / (1.0 + np.exp(-z))
    for e in range(n_eval):
        k = int(params[_u(p0 + HEADER + NODE_RECORD * e)])
        fs[_u(f + k)] = fs[_u(new + k)]
