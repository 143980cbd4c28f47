"""NEAT as a node algorithm (hevo/strategy.py NEAT, hevo/controller/neat_net.py): the compiled network steps as
neat-python's RecurrentNetwork, genomes beyond the capacity are never selected, the robot's fixed-point
runtime refuses it with a reason.  Resume, kill -9 and thread independence: tests/test_evolve.py."""

from __future__ import annotations

import pickle
import random

import neat
import numpy as np
import pytest

from hevo.config import ConfigError, load_node
from hevo.controller.fixed import QuantisationError, quantise
from hevo.controller.neat_net import encode
from hevo.controller.preprogrammed import behaviour_from
from hevo.controller.program import (
    KIND_ARBITRATOR,
    KIND_PRIMITIVE,
    NET_NEAT,
    Controller,
    Node,
    compile_program,
)
from hevo.sim.world import SENSORS
from hevo.strategy import NEAT, neat_config

N_SENSORS = len(SENSORS)


def grown_genomes(n_in: int, n_out: int, n: int, seed: int = 0):
    """neat-python genomes with hidden neurons, recurrent and self links: NEAT's minimal networks mutated."""
    cfg = neat_config(n, n_in, n_out)
    random.seed(seed)
    cfg.genome_config.innovation_tracker = neat.innovation.InnovationTracker()
    out = []
    for key in range(n):
        g = cfg.genome_type(key)
        g.configure_new(cfg.genome_config)
        for _ in range(key % 7):
            g.mutate_add_node(cfg.genome_config)
            for _ in range(3):
                g.mutate_add_connection(cfg.genome_config)
        out.append(g)
    return cfg, out


def test_the_compiled_network_steps_as_neat_pythons_recurrent_network():
    cfg, genomes = grown_genomes(6, 2, 24)
    assert max(len(g.nodes) for g in genomes) >= 8, "the test needs hidden neurons"
    prog = compile_program(Node("p", KIND_PRIMITIVE, list(range(6)), 16, n_out=2, network=NET_NEAT, max_links=128))
    rng = np.random.default_rng(1)
    worst = 0.0
    for g in genomes:
        vec = encode(g, cfg.genome_config, 16, 128)
        assert vec is not None and vec.shape == (prog.evolve_length,)
        ref, ours = neat.nn.RecurrentNetwork.create(g, cfg), Controller(prog, vec)
        for _ in range(40):
            x = rng.random(6)
            want = ref.activate(list(x))
            got, _ = ours.step(np.concatenate([x, np.zeros(N_SENSORS - 6)]))
            worst = max(worst, abs(want[0] - got[0]), abs(want[1] - got[1]))
        ours.reset()  # a reset network starts again from zero, as neat-python's reset()
        ref.reset()
        x = rng.random(6)
        assert ours.step(np.concatenate([x, np.zeros(N_SENSORS - 6)]))[0][:2] == pytest.approx(
            ref.activate(list(x)), abs=1e-12
        )
    assert worst < 1e-12  # the kernels may contract a multiply-add; nothing more


def test_a_genome_grown_beyond_the_capacity_is_never_selected():
    cfg, genomes = grown_genomes(4, 2, 10)
    assert encode(genomes[3], cfg.genome_config, 1, 128) is None  # 3 hidden neurons, room for 1
    strategy = NEAT(size=10, inputs=4, outputs=2, hidden=0, max_links=64)
    state = strategy.init(np.random.default_rng(0), 0, None)
    cfg, population, species, repro, _ = strategy.restore(state)
    for g in list(population.values())[:4]:  # grow four of them past the capacity
        g.mutate_add_node(cfg.genome_config)
    first = list(population)
    state = strategy._state(cfg, population, species, repro.innovation_tracker, 0)
    assert state["overflow"].sum() == 4 and not state["population"][state["overflow"]].any()
    fitness = np.where(state["overflow"], 10.0, np.arange(10.0))  # the overflowed ones "scored" best
    rng = np.random.default_rng(1)
    after = strategy.tell(state, fitness, rng)
    told = pickle.loads(after["neat"].tobytes())["population"]
    assert after["population"].shape == (10, state["population"].shape[1]) and len(told) == 10
    # the elites kept are the best in-capacity genomes, never an overflowed one
    kept = [k for k in told if k in first]
    assert kept and all(not state["overflow"][first.index(k)] for k in kept)


def test_the_robots_runtime_refuses_a_neat_network_with_the_reason():
    turn = behaviour_from({"behaviour": "turn-left"}).node("turn-left")
    fwd = behaviour_from({"behaviour": "move-forward"}).node("forward")
    vec = np.zeros(compile_program(Node("x", KIND_PRIMITIVE, [0], 4, network=NET_NEAT, max_links=8)).evolve_length)
    prim = Node("neat-prim", KIND_PRIMITIVE, [0], 4, params=vec, network=NET_NEAT, max_links=8)
    arb = Node(
        "root",
        KIND_ARBITRATOR,
        [0, 3],
        4,
        children=[prim, turn, fwd],
        params=np.zeros(
            compile_program(Node("y", KIND_ARBITRATOR, [0, 3], 4, children=[prim, turn, fwd])).evolve_length
        ),
    )
    why = "root/neat-prim: NEAT networks have no fixed-point runtime.*hevo offboard"
    with pytest.raises(QuantisationError, match=why):
        quantise(compile_program(arb))


def test_a_neat_arbitrator_picks_the_child_of_its_highest_output():
    """Output 0 stays at sigma(0) = 0.5; output 1, sigma(5 (20 x - 1)), is far above it while the input x is
    on and far below while it is off: the second child takes over the step after the input came on, the first
    the step after it went off."""
    cfg, genomes = grown_genomes(1, 2, 1)
    g = genomes[0]
    for cg in g.connections.values():  # neat-python's full recurrent start links each output to itself too
        cg.weight = 20.0 if cg.key == (-1, 1) else 0.0
    g.nodes[0].bias, g.nodes[1].bias = 0.0, -1.0
    vec = encode(g, cfg.genome_config, 2, 8)
    a = behaviour_from({"behaviour": "move-forward"}).node("a")
    b = behaviour_from({"behaviour": "move-forward"}).node("b")
    root = Node("root", KIND_ARBITRATOR, [0], 2, children=[a, b], params=vec, network=NET_NEAT, max_links=8)
    c = Controller(compile_program(root))
    sv = np.zeros(N_SENSORS)
    leaves = []
    for on in (0, 1, 1, 0, 0):
        sv[0] = on
        leaves.append(c.step(sv)[1])
    # step 1 reads the outputs after step 0 (both 0 -> first child), step 2 those after step 1 (output 1 high)
    assert leaves == ["root/a", "root/a", "root/b", "root/b", "root/a"]


NODE = """\
name: n
task: turn-left
inputs: [ir_front_right, ir_left]
hidden: 4
evolution: {{algorithm: {alg}{extra}}}
"""


def test_the_neat_options_enter_the_digest_of_a_neat_node_only(tmp_path):
    def load(alg, extra=""):
        p = tmp_path / "n.yaml"
        p.write_text(NODE.format(alg=alg, extra=extra))
        return load_node(p)

    assert load("ga").digest() == load("ga", ", neat: {max_links: 9}").digest()
    assert load("neat").digest() != load("neat", ", neat: {max_links: 9}").digest() != load("ga").digest()
    p = tmp_path / "s.yaml"
    p.write_text(NODE.format(alg="neat", extra="") + "start_from: m\n")
    with pytest.raises(ConfigError, match="start_from: a NEAT node starts from NEAT's minimal networks"):
        load_node(p)
