"""A controller tree compiled to one flat program, and the one definition of how it steps.

A tree of behaviour arbitrators and behaviour primitives (paper §3, Fig. 1) becomes three arrays that numba
kernels and the C generator both read:

    nodes  int64 (N, NCOL)  one row per node *instance*, in depth-first pre-order (root = row 0), so the
                            subtree of node n is rows n .. nodes[n, K_END] - 1
    links  int64 (M,)       the sensor indices each node reads and the node rows of each arbitrator's children
    params float64 (P,)     every CTRNN genome and every preprogrammed behaviour's arguments, at K_PARAM

A node reused under two arbitrators (Follow Wall under Solve Maze and Return to Room) is two instances with
their own state.  Per-episode state is a float array (CTRNN rate, y, z, o) and an int array (istate[0] = the
row of the locking behaviour holding control or -1; one slot per arbitrator = its active child; two per
preprogrammed behaviour = segment and step within it, or, for the steering behaviour, its last reading in Q12;
its float walk keeps that reading in one float slot).

Semantics, defined here once (docs/controller.md, paper §3 and §6):

- An arbitrator picks the child whose output was highest at the *previous* step (first maximum on ties; all
  outputs are 0 after a reset, so the first child starts), then steps its own CTRNN on this step's inputs.
- A child that becomes active is reset, with its whole subtree; only the active path is stepped.
- A locking preprogrammed behaviour (turn 90 degrees) holds control until its script ends: while it runs every
  arbitrator above it keeps integrating its inputs, but its choice is ignored.  When the script ends the lock
  is released and the behaviour rewinds, so choosing it again starts a new turn.
- Each node reads only its own sensors.  A primitive's outputs are wheel commands in [0, 1] (0.5 = stop) and,
  for a third output, the clean actuator (on above 0.5).  `wheels` = [left, right, clean].
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba as nb
import numpy as np

from hevo.controller.ctrnn import Layout, ctrnn_reset, ctrnn_step
from hevo.controller.neat_net import neat_reset, neat_step, state_length, vector_length
from hevo.sim.jitopts import FASTMATH, fmax, fmin

# node kinds
KIND_PRIMITIVE, KIND_ARBITRATOR, KIND_PREPROGRAMMED = 0, 1, 2
# preprogrammed behaviours: a linear reflex of the node's inputs (hevo 0.1's follow wall, move forward), a timed
# motion script (turn 90 degrees, locking), an offline behaviour (push button: the robot stands still for the
# cycle; the simulator applies its end result and advances the clock, the robot calls a hardware hook), and
# JBotEvolver's corridor steering (follow wall: full speed, one wheel slowed by the lateral IR readings)
PP_NONE, PP_LINEAR, PP_SCRIPT, PP_OFFLINE, PP_STEER = 0, 1, 2, 3, 4
# columns of `nodes`
K_KIND, K_NIN, K_NHID, K_NOUT, K_IN, K_CHILD, K_PARAM, K_FSTATE, K_ISTATE, K_END, K_PP, K_LOCKING, K_KEEP = range(13)
K_NET, K_DIRECT = 13, 14
NCOL = 15
# an evolved node's network (K_NET): the paper's CTRNN, or a NEAT network (hevo/controller/neat_net.py)
NET_CTRNN, NET_NEAT = 0, 1


@dataclass
class Node:
    """One node of a trained tree, as the compiler takes it."""

    name: str
    kind: int
    inputs: list[int]  # sensor indices (hevo.sim.world.SENSORS)
    hidden: int = 0
    children: list[Node] = field(default_factory=list)
    params: np.ndarray | None = None  # CTRNN genome or preprogrammed arguments; None = the genome under evolution
    pp: int = PP_NONE
    locking: bool = False
    n_out: int = 2  # a primitive's outputs: the two wheels, and optionally the clean actuator
    keep_outputs: bool = False  # an arbitrator's reset of a newly chosen child keeps its output accumulators
    network: int = NET_CTRNN  # NET_NEAT: `hidden` and `max_links` are the NEAT network's capacity
    max_links: int = 0
    # a preprogrammed behaviour that sets the wheel speeds itself, as JBotEvolver's do: they move the robot in
    # the cycle it runs, without the wheel actuator's noise; a network's command moves it one cycle later
    # (hevo/sim/kernel.py, docs/simulator.md).  A direct offline behaviour is JBotEvolver's push button, whose
    # press the simulator applies by JBotEvolver's rules (hevo.controller.preprogrammed.PushButton)
    direct: bool = False

    @property
    def n_outputs(self) -> int:
        return len(self.children) if self.kind == KIND_ARBITRATOR else self.n_out

    def param_length(self) -> int:
        if self.kind == KIND_PREPROGRAMMED:
            return 0 if self.params is None else len(self.params)
        if self.network == NET_NEAT:
            return vector_length(self.n_outputs, self.hidden, self.max_links)
        return Layout(len(self.inputs), self.hidden, self.n_outputs).genome_length


@dataclass
class Program:
    nodes: np.ndarray
    links: np.ndarray
    params: np.ndarray
    names: list[str]  # per row: the node's path from the root, "rescue/solve-maze/turn-left"
    n_fstate: int
    n_istate: int
    evolve_offset: int = -1  # where the genome under evolution goes in `params` (-1: none)
    evolve_length: int = 0

    @property
    def size(self) -> int:
        return self.nodes.shape[0]

    def root_child(self, leaves: np.ndarray) -> np.ndarray:
        """Per entry of an active-leaf log (-1 after an episode ended), the index of the root's child whose
        subtree held control (-1 there too); all 0 when the root is not an arbitrator."""
        if self.nodes[0, K_KIND] != KIND_ARBITRATOR:
            return np.where(leaves >= 0, 0, -1)
        kids = self.links[self.nodes[0, K_CHILD] : self.nodes[0, K_CHILD] + self.nodes[0, K_NOUT]]
        out = np.full(leaves.shape, -1)
        for i, k in enumerate(kids):
            out[(leaves >= k) & (leaves < self.nodes[k, K_END])] = i
        return out

    def active_shares(self, leaves: np.ndarray) -> dict[str, float]:
        """Share of recorded control cycles in which each child of the root held control, from a recording's
        active-leaf log (-1 after an episode ended): shows which sub-controllers an arbitrator actually uses."""
        if self.nodes[0, K_KIND] != KIND_ARBITRATOR:
            return {}
        kids = self.links[self.nodes[0, K_CHILD] : self.nodes[0, K_CHILD] + self.nodes[0, K_NOUT]]
        chosen = self.root_child(leaves)
        n = max(int((chosen >= 0).sum()), 1)
        return {self.names[k].split("/")[1]: float((chosen == i).sum() / n) for i, k in enumerate(kids)}

    def sensors_read(self) -> set[int]:
        """The sensor indices (hevo.sim.world.SENSORS) that some node of the program reads."""
        return {int(self.links[r[K_IN] + j]) for r in self.nodes for j in range(r[K_NIN])}

    def with_genome(self, genome: np.ndarray) -> np.ndarray:
        """The parameter array with `genome` written into the evolving node's block."""
        p = self.params.copy()
        if self.evolve_offset >= 0:
            p[self.evolve_offset : self.evolve_offset + self.evolve_length] = genome
        return p


def compile_program(root: Node) -> Program:
    """Lay out the tree depth-first; at most one node may be the one under evolution (params None)."""
    rows: list[list[int]] = []
    links: list[int] = []
    params: list[np.ndarray] = []
    names: list[str] = []
    counters = {"p": 0, "f": 0, "i": 1}
    evolving: list[tuple[int, int]] = []

    def visit(node: Node, path: str) -> int:
        row = len(rows)
        rows.append([0] * NCOL)
        names.append(f"{path}/{node.name}" if path else node.name)
        r = rows[row]
        n_in = len(node.inputs)
        r[K_KIND], r[K_NIN], r[K_NHID], r[K_NOUT] = node.kind, n_in, node.hidden, node.n_outputs
        r[K_IN] = len(links)
        links.extend(node.inputs)
        length = node.param_length()
        r[K_PARAM] = counters["p"]
        if node.params is None and node.kind != KIND_PREPROGRAMMED:
            evolving.append((counters["p"], length))
            params.append(np.zeros(length))
        else:
            p = np.asarray(node.params if node.params is not None else [], dtype=np.float64)
            if p.shape != (length,):
                raise ValueError(f"node {names[row]}: {p.shape[0]} parameters, expected {length}")
            params.append(p)
        counters["p"] += length
        r[K_PP], r[K_LOCKING] = node.pp, int(node.locking)
        r[K_KEEP] = int(node.keep_outputs and node.kind == KIND_ARBITRATOR)
        r[K_NET] = node.network if node.kind != KIND_PREPROGRAMMED else NET_CTRNN
        r[K_DIRECT] = int(node.direct and node.kind == KIND_PREPROGRAMMED)
        if r[K_NET] == NET_NEAT:
            r[K_FSTATE] = counters["f"]
            counters["f"] += state_length(n_in, node.n_outputs, node.hidden)
        elif node.kind != KIND_PREPROGRAMMED:
            r[K_FSTATE] = counters["f"]
            counters["f"] += 3 * node.hidden + node.n_outputs
        elif node.pp == PP_STEER:  # its last reading
            r[K_FSTATE] = counters["f"]
            counters["f"] += 1
        r[K_ISTATE] = counters["i"]
        counters["i"] += 1 if node.kind == KIND_ARBITRATOR else (2 if node.kind == KIND_PREPROGRAMMED else 0)
        if node.kind == KIND_ARBITRATOR:
            if len(node.children) < 2:
                raise ValueError(f"arbitrator {names[row]} needs at least two children")
            r[K_CHILD] = len(links)
            slot = len(links)
            links.extend([0] * len(node.children))
            for i, ch in enumerate(node.children):
                links[slot + i] = visit(ch, names[row])
        r[K_END] = len(rows)
        return row

    visit(root, "")
    if len(evolving) > 1:
        raise ValueError("only one node can be under evolution at a time")
    prog = Program(
        nodes=np.array(rows, dtype=np.int64).reshape(-1, NCOL),
        links=np.array(links, dtype=np.int64),
        params=np.concatenate(params) if params else np.zeros(0),
        names=names,
        n_fstate=max(counters["f"], 1),
        n_istate=counters["i"],
    )
    if evolving:
        prog.evolve_offset, prog.evolve_length = evolving[0]
    return prog


# ---------------------------------------------------------------- stepping (numba; the C mirrors this)


# The arbitration rules and the tree walk (`walk`), written once for the float controller (`program_step`) and the
# fixed-point one (hevo/controller/fixed_nb.py); the robot's C runtime spells the same walk out
# (firmware/hevo_runtime.h), and tests hold the three together bit for bit.


@nb.njit(cache=True, error_model="numpy", inline="always")
def holds_lock(ist, links, child0, held):
    """Whether the arbitrator's current child (`held`-th of the children listed at `links[child0:]`) is a
    preprogrammed behaviour holding the lock (`ist[0]`: its row).  Only that arbitrator is held, as
    JBotEvolver's BehaviorController asks only its own current child `isLocked()`: one higher up may still
    switch away, abandoning the behaviour."""
    return ist[0] >= 0 and held >= 0 and links[child0 + held] == ist[0]


@nb.njit(cache=True, error_model="numpy", inline="always")
def choose_child(outputs, o0, c, locked, held):
    """The child an arbitrator hands control to: the one it holds while its current child, a preprogrammed
    behaviour, has locked control, else the first maximum of its previous-step outputs `outputs[o0:o0 + c]`
    (float outputs, or the fixed-point pre-activations, which keep their order)."""
    if locked:
        return held
    choice = 0
    best = outputs[o0]
    for i in range(1, c):
        if outputs[o0 + i] > best:
            best = outputs[o0 + i]
            choice = i
    return choice


@nb.njit(cache=True, error_model="numpy", inline="always")
def arbitrate(outputs, o0, c, ist, links, child0, slot):
    """An arbitrator's choice this cycle, as JBotEvolver's BehaviorController makes it: its current child while
    that is a preprogrammed behaviour holding the lock, else the first maximum of its previous-step outputs."""
    return choose_child(outputs, o0, c, holds_lock(ist, links, child0, ist[slot]), ist[slot])


@nb.njit(cache=True, error_model="numpy", inline="always")
def take_choice(ist, slot, choice):
    """Record an arbitrator's choice; True when it is a new child, whose subtree the caller then resets (in its
    own arithmetic).  A lock held below the child left is abandoned with it."""
    if choice == ist[slot]:
        return False
    ist[slot] = choice
    ist[0] = -1
    return True


@nb.njit(cache=True, error_model="numpy", inline="always")
def script_tick(params, p0, ist, s, n, locking):
    """One cycle of a scripted preprogrammed behaviour (params: n_segments, then left, right, steps per
    segment): returns the index of this cycle's (left, right) in `params`.  A locking script holds control
    (`ist[0] = n`) until its last segment ends, then rewinds and releases it."""
    seg = ist[s]
    q = p0 + 1 + 3 * seg
    if locking:
        ist[0] = n
    ist[s + 1] += 1
    if ist[s + 1] >= int(params[q + 2]):
        ist[s] = seg + 1
        ist[s + 1] = 0
        if ist[s] >= int(params[p0]):
            ist[s] = 0
            if ist[0] == n:
                ist[0] = -1
    return q


@nb.njit(cache=True, error_model="numpy", inline="always")
def steer(left, right, prev, near):
    """JBotEvolver's corridor rule (MoveForwardBehavior), in either arithmetic: from the lateral IR readings
    and the last one kept (`prev`, 0 = none yet), which wheel to slow (1: the right one, turning away from the
    left wall; -1: the left one; 0: neither) and the reading to keep.  A wall nearer than `near` is steered
    away from; otherwise the robot keeps its distance to the nearer wall, turning away while it nears it and
    towards it while it recedes."""
    if prev == 0:
        if left > right:
            prev = left
        if right > left:
            prev = right
    if left > right and left > near:
        return 1, prev
    if right > left and right > near:
        return -1, prev
    if left > right:
        return (1 if prev < left else -1), left
    if right > left:
        return (-1 if prev < right else 1), right
    return 0, prev


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _reset_node(nodes, params, n, fs, ist, keep_outputs):
    k = nodes[n, K_KIND]
    if k == KIND_PREPROGRAMMED:
        if nodes[n, K_PP] == PP_STEER:
            if not keep_outputs:  # JBotEvolver's behaviour keeps its reading through a sample
                fs[nodes[n, K_FSTATE]] = 0.0
            return
        s = nodes[n, K_ISTATE]
        ist[s] = 0
        ist[s + 1] = 0
        return
    a, b, c = nodes[n, K_NIN], nodes[n, K_NHID], nodes[n, K_NOUT]
    p0 = nodes[n, K_PARAM]
    f = nodes[n, K_FSTATE]
    if nodes[n, K_NET] == NET_NEAT:
        neat_reset(fs, f, 2 * (a + b + c))
    else:
        ctrnn_reset(params, p0, fs, f, a, b, c, keep_outputs)
    if k == KIND_ARBITRATOR:
        ist[nodes[n, K_ISTATE]] = -1


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def reset_subtree(nodes, params, n, fs, ist, keep_outputs):
    """Node `n` and every node below it to their start state (`keep_outputs`: see ctrnn_reset)."""
    for m in range(n, nodes[n, K_END]):
        _reset_node(nodes, params, m, fs, ist, keep_outputs)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def program_reset(nodes, params, fs, ist):
    """Start of a sample: every node reset, nothing locked."""
    reset_subtree(nodes, params, 0, fs, ist, False)
    ist[0] = -1


@nb.njit(cache=True, error_model="numpy", inline="always")
def outputs_at(nodes, n):
    """Where in the float state an evolved node's outputs are."""
    if nodes[n, K_NET] == NET_NEAT:
        return nodes[n, K_FSTATE] + nodes[n, K_NIN]
    return nodes[n, K_FSTATE] + 3 * nodes[n, K_NHID]


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _step_network(nodes, links, params, n, fs, sv, xin, jbot):
    a, b, c = nodes[n, K_NIN], nodes[n, K_NHID], nodes[n, K_NOUT]
    i0 = nodes[n, K_IN]
    for j in range(a):
        xin[j] = sv[links[i0 + j]]
    p0 = nodes[n, K_PARAM]
    f = nodes[n, K_FSTATE]
    if nodes[n, K_NET] == NET_NEAT:
        neat_step(params, p0, fs, f, xin, a, c, b)
        return
    ctrnn_step(params, p0, fs, f, xin, a, b, c, jbot)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _step_preprogrammed(nodes, links, params, n, fs, ist, sv, wheels):
    p0 = nodes[n, K_PARAM]
    if nodes[n, K_PP] == PP_STEER:
        # params: the full and the slowed wheel command, the near threshold; inputs: right, left lateral IR
        i0 = nodes[n, K_IN]
        f = nodes[n, K_FSTATE]
        slow, fs[f] = steer(sv[links[i0 + 1]], sv[links[i0]], fs[f], params[p0 + 2])
        wheels[0] = params[p0 + 1] if slow < 0 else params[p0]
        wheels[1] = params[p0 + 1] if slow > 0 else params[p0]
        return
    if nodes[n, K_PP] == PP_LINEAR:
        # params: bias_l, bias_r, then the weights of each input on the left and on the right wheel
        a = nodes[n, K_NIN]
        i0 = nodes[n, K_IN]
        wl = params[p0]
        wr = params[p0 + 1]
        for j in range(a):
            x = sv[links[i0 + j]]
            wl += params[p0 + 2 + j] * x
            wr += params[p0 + 2 + a + j] * x
        wheels[0] = fmin(fmax(wl, 0.0), 1.0)
        wheels[1] = fmin(fmax(wr, 0.0), 1.0)
        return
    if nodes[n, K_PP] == PP_OFFLINE:  # params: duration in cycles, reach; the kernel applies the end result
        wheels[0] = 0.5
        wheels[1] = 0.5
        return
    # PP_SCRIPT: params: n_segments, then (left, right, steps) per segment
    q = script_tick(params, p0, ist, nodes[n, K_ISTATE], n, nodes[n, K_LOCKING] != 0)
    wheels[0] = params[q]
    wheels[1] = params[q + 1]


@nb.njit(cache=True, error_model="numpy", inline="always")
def walk(net, behave, reset, rank, outs, nodes, links, prm, st, ist, x, out, jbot):
    """One control cycle of any tree, in either arithmetic, from the inputs `x`: writes (left, right, clean)
    to `out`, returns the active leaf's row.  From the root down, each arbitrator hands control to the child
    its previous-step outputs chose (resetting it when it is a new one), then steps its own network; the leaf
    writes the commands.

    The float walk (`program_step`) and the fixed-point one (hevo/controller/fixed_nb.py) differ only in the
    operations they pass, compiled functions numba specialises the walk to, over their state tuple `st`:

        net(nodes, links, prm, st, n, x, jbot)          step node n's network on the inputs x
        behave(nodes, links, prm, st, ist, n, x, out)   node n's preprogrammed behaviour: its commands into out
        reset(nodes, prm, st, ist, n, keep_outputs)     node n and its subtree to their start state
        rank(nodes, st, n) -> (values, offset)          what an arbitrator chooses by: its previous-step outputs
        outs(nodes, st, n) -> (values, offset)          a primitive's outputs

    `ist` is the integer state both share.  Both node tables keep the columns read here at the K_* positions.
    """
    n = 0
    while True:
        kind = nodes[n, K_KIND]
        if kind == KIND_ARBITRATOR:
            slot = nodes[n, K_ISTATE]
            values, o0 = rank(nodes, st, n)
            choice = arbitrate(values, o0, nodes[n, K_NOUT], ist, links, nodes[n, K_CHILD], slot)
            net(nodes, links, prm, st, n, x, jbot)
            child = links[nodes[n, K_CHILD] + choice]
            if take_choice(ist, slot, choice):
                reset(nodes, prm, st, ist, child, nodes[n, K_KEEP] != 0)
            n = child
        elif kind == KIND_PRIMITIVE:
            net(nodes, links, prm, st, n, x, jbot)
            values, o0 = outs(nodes, st, n)
            out[0] = values[o0]
            out[1] = values[o0 + 1]
            out[2] = values[o0 + 2] if nodes[n, K_NOUT] > 2 else 0
            return n
        else:
            out[2] = 0
            behave(nodes, links, prm, st, ist, n, x, out)
            return n


# the float arithmetic's operations; its state tuple is (fs, xin): the float state and an input buffer


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _net(nodes, links, prm, st, n, x, jbot):
    _step_network(nodes, links, prm, n, st[0], x, st[1], jbot)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _behave(nodes, links, prm, st, ist, n, x, out):
    _step_preprogrammed(nodes, links, prm, n, st[0], ist, x, out)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _reset(nodes, prm, st, ist, n, keep_outputs):
    reset_subtree(nodes, prm, n, st[0], ist, keep_outputs)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _outputs(nodes, st, n):
    return st[0], outputs_at(nodes, n)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def program_step(nodes, links, params, st, ist, sv, wheels, jbot):
    """One control cycle from sensor vector `sv`: writes the wheel commands, returns the row of the primitive
    that produced them (the active leaf).  `st` is the state tuple `(fs, xin)`, built once an episode: built
    here, each cycle, it cost a reference count in and out per array and cycle."""
    return walk(_net, _behave, _reset, _outputs, _outputs, nodes, links, params, st, ist, sv, wheels, jbot)


def max_inputs(prog: Program) -> int:
    return int(max(1, prog.nodes[:, K_NIN].max()))


class Controller:
    """A compiled tree stepped from Python (tests, the off-board runner); kernels call `program_step`."""

    def __init__(self, prog: Program, genome: np.ndarray | None = None, jbot_compat: bool = True):
        self.prog = prog
        self.params = prog.with_genome(genome) if genome is not None else prog.params.copy()
        self.jbot_compat = jbot_compat
        self.fs = np.zeros(prog.n_fstate)
        self.ist = np.zeros(prog.n_istate, dtype=np.int64)
        self.xin = np.zeros(max_inputs(prog))
        self.st = (self.fs, self.xin)  # the walk's state tuple
        self.wheels = np.zeros(3)
        self.reset()

    def reset(self) -> None:
        program_reset(self.prog.nodes, self.params, self.fs, self.ist)

    def step(self, sensors: np.ndarray) -> tuple[np.ndarray, str]:
        """[left, right, clean] commands in [0, 1] and the path of the active primitive."""
        sv = np.ascontiguousarray(sensors, dtype=np.float64)
        p = self.prog
        leaf = program_step(p.nodes, p.links, self.params, self.st, self.ist, sv, self.wheels, self.jbot_compat)
        return self.wheels.copy(), p.names[leaf]

    def active_child(self, row: int = 0) -> int:
        """Index of the active child of the arbitrator at `row` (-1 before its first step)."""
        return int(self.ist[self.prog.nodes[row, K_ISTATE]])

    @property
    def locked(self) -> bool:
        return bool(self.ist[0] >= 0)
