"""Evaluating genomes of one node on a set of samples — shared by evolution and post-evaluation.

What is evaluated is a `Subject`: the node's config and task, and the compiled program of the node's subtree
(its trained children fixed, its own genome the one being varied).  Random streams are keyed, never
sequential: a sample is `SeedSequence(seed, spawn_key=(purpose, ...))`, so a run is a pure function of
(config, seed) whatever the number of workers, threads or interruptions.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hevo.config import NodeConfig
from hevo.controller.program import KIND_PRIMITIVE, NET_NEAT, Node, Program, compile_program
from hevo.sim.kernel import ctrnn_program, simulate
from hevo.sim.outcomes import Outcomes, Recording
from hevo.sim.world import SampleBatch
from hevo.tasks import Task
from hevo.tasks.fitness import f_derived

# spawn-key purposes: POSTEVAL selects each node's run, FRESH reports it (never selected on)
SAMPLES, GA, INIT, POSTEVAL, FRESH, NOVELTY = 0, 1, 2, 3, 4, 5


def keyed(seed: int, *key: int) -> np.random.SeedSequence:
    return np.random.SeedSequence(seed, spawn_key=tuple(int(k) for k in key))


@dataclass
class Subject:
    """A node under evolution or post-evaluation, with everything needed to score one of its genomes."""

    config: NodeConfig
    task: Task
    program: Program
    start: np.ndarray | None = None  # incremental evolution: the genome every run's population starts from

    @classmethod
    def primitive(cls, config: NodeConfig) -> Subject:
        """A stand-alone behaviour primitive (a single node file)."""
        if config.evolution.algorithm == "neat":
            node = Node("primitive", KIND_PRIMITIVE, config.input_ids, config.hidden, n_out=config.n_outputs,
                        network=NET_NEAT, max_links=config.evolution.neat.max_links)  # fmt: skip
            return cls(config, config.make_task(), compile_program(node))
        return cls(config, config.make_task(), ctrnn_program(config.input_ids, config.hidden, config.n_outputs))

    @property
    def genome_length(self) -> int:
        return self.program.evolve_length


def generation_samples(subject: Subject, run: int, generation: int) -> SampleBatch:
    """The samples every genome of this generation meets (common random numbers)."""
    ev = subject.config.evolution
    task = subject.task
    n = ev.samples
    cfgs = task.train_configs
    seeds = [keyed(ev.seed, SAMPLES, run, generation, k) for k in range(n)]
    return task.samples(seeds, [cfgs[k % len(cfgs)] for k in range(n)])


def posteval_samples(subject: Subject, per_config: int, fresh: bool = False) -> SampleBatch:
    """`per_config` samples of every environment configuration; the same for every run of the node.  The
    `fresh` set draws the same configurations from another stream: the figures reported for a selected run
    come from samples it was not selected on."""
    seed = subject.config.evolution.seed
    task = subject.task
    cfgs = [c for c in task.posteval_configs for _ in range(per_config)]
    idx = [k for _ in task.posteval_configs for k in range(per_config)]
    purpose = FRESH if fresh else POSTEVAL
    return task.samples([keyed(seed, purpose, c, k) for c, k in zip(cfgs, idx, strict=True)], cfgs)


@dataclass
class Evaluation:
    fitness: np.ndarray  # (G, S) per episode
    solved: np.ndarray  # (G, S) bool
    outcomes: Outcomes
    recording: Recording | None

    @property
    def steps(self) -> int:
        return int(self.outcomes.steps.sum())


def evaluate(subject: Subject, genomes: np.ndarray, batch: SampleBatch, record: int = 0) -> Evaluation:
    node, task = subject.config, subject.task
    genomes = np.atleast_2d(genomes)
    params = replace(task.sim_params(), jbot_compat=node.ctrnn.jbot_compat)
    valid = node.valid_masks()
    out, rec = simulate(
        genomes, batch, program=subject.program, steps=node.max_steps, params=params, valid=valid, record=record,
        ir_table=task.ir_table,
    )  # fmt: skip
    shape = (genomes.shape[0], batch.size)
    if valid is not None:
        fit = f_derived(out, task.solved(out), len(task.phases), node.max_steps)
    else:
        fit = task.fitness(out, batch, node.max_steps)
    return Evaluation(fit.reshape(shape), task.solved(out).reshape(shape), out, rec)
