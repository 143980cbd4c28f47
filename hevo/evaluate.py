"""Evaluating genomes of one node on a set of samples — shared by evolution and post-evaluation.

Random streams are keyed, never sequential: a sample is `SeedSequence(seed, spawn_key=(purpose, ...))`, so
a run is a pure function of (config, seed) whatever the number of workers, threads or interruptions.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hevo.config import NodeConfig
from hevo.sim.kernel import Outcomes, Recording, ctrnn_program, simulate
from hevo.sim.world import SampleBatch
from hevo.tasks import Task

# spawn-key purposes
SAMPLES, GA, INIT, POSTEVAL = 0, 1, 2, 3


def keyed(seed: int, *key: int) -> np.random.SeedSequence:
    return np.random.SeedSequence(seed, spawn_key=tuple(int(k) for k in key))


def generation_samples(node: NodeConfig, task: Task, run: int, generation: int) -> SampleBatch:
    """The samples every genome of this generation meets (common random numbers)."""
    n = node.evolution.samples
    seed = node.evolution.seed
    return task.samples(
        [keyed(seed, SAMPLES, run, generation, k) for k in range(n)], [k % task.n_configs for k in range(n)]
    )


def posteval_samples(node: NodeConfig, task: Task, per_config: int) -> SampleBatch:
    """`per_config` samples of every environment configuration; the same for every run of the node."""
    seed = node.evolution.seed
    cfgs = [c for c in range(task.n_configs) for _ in range(per_config)]
    idx = [k for _ in range(task.n_configs) for k in range(per_config)]
    return task.samples([keyed(seed, POSTEVAL, c, k) for c, k in zip(cfgs, idx, strict=True)], cfgs)


@dataclass
class Evaluation:
    fitness: np.ndarray  # (G, S) per episode
    solved: np.ndarray  # (G, S) bool
    outcomes: Outcomes
    recording: Recording | None

    @property
    def steps(self) -> int:
        return int(self.outcomes.steps.sum())


def evaluate(node: NodeConfig, task: Task, genomes: np.ndarray, batch: SampleBatch, record: int = 0) -> Evaluation:
    genomes = np.atleast_2d(genomes)
    params = replace(task.sim_params(), jbot_compat=node.ctrnn.jbot_compat)
    out, rec = simulate(
        genomes,
        batch,
        program=ctrnn_program(node.input_ids, node.hidden),
        steps=node.max_steps,
        params=params,
        record=record,
    )
    shape = (genomes.shape[0], batch.size)
    fit = task.fitness(out, batch, node.max_steps).reshape(shape)
    return Evaluation(fit, task.solved(out).reshape(shape), out, rec)
