"""Novelty search (Lehman & Stanley 2011) as a node's fitness option, alone or blended with the task's fitness.

A genome's behaviour is where the robot ended in each of the generation's samples: (x, y) per sample, in the
samples' order, which cycles through the task's environment configurations the same way every generation
(hevo.evaluate.generation_samples), so behaviours of different generations compare.  Its novelty is the mean
distance to its k nearest behaviours among the rest of the generation and the archive; each generation adds
every genome's behaviour to the archive with probability `archive_rate` (the oldest leave beyond
`archive_size`).  The score the EA selects on is (1 - weight) * f + weight * n, f the task's fitness and n the
novelty, each scaled to [0, 1] over the generation; `weight: 1` is pure novelty search.  What a run records
and selects its best genome by stays the task's fitness.  The archive is part of the run's checkpoint.
"""

from __future__ import annotations

import numpy as np

from hevo.sim.outcomes import Outcomes


def behaviours(out: Outcomes, n_genomes: int) -> np.ndarray:
    """(genomes, 2 * samples): the final (x, y) of each of a genome's episodes (genome-major, as simulated)."""
    return np.ascontiguousarray(out.final_xy, dtype=np.float64).reshape(n_genomes, -1)


def novelty(bc: np.ndarray, archive: np.ndarray, k: int) -> np.ndarray:
    """Mean Euclidean distance of each behaviour to its k nearest among the others and the archive."""
    others = np.concatenate([bc, archive.reshape(-1, bc.shape[1])]) if archive.size else bc
    k = max(1, min(k, others.shape[0] - 1))
    out = np.empty(len(bc))
    for i, b in enumerate(bc):  # a row at a time: the archive may hold thousands of behaviours
        d = np.sqrt(((others - b) ** 2).sum(axis=1))
        d[i] = np.inf  # not itself
        out[i] = np.sort(d)[:k].mean()
    return out


def _unit(v: np.ndarray) -> np.ndarray:
    span = v.max() - v.min()
    return (v - v.min()) / span if span > 0 else np.zeros_like(v)


def blend(fitness: np.ndarray, nov: np.ndarray, weight: float) -> np.ndarray:
    """The score selection uses: (1 - weight) * fitness + weight * novelty, both scaled to [0, 1]."""
    return (1.0 - weight) * _unit(fitness) + weight * _unit(nov)


def grow_archive(archive: np.ndarray, bc: np.ndarray, rng: np.random.Generator, rate: float, size: int) -> np.ndarray:
    """The archive with each behaviour added with probability `rate`, the oldest dropped beyond `size`."""
    added = bc[rng.random(len(bc)) < rate]
    grown = np.concatenate([archive.reshape(-1, bc.shape[1]), added]) if archive.size else added
    return grown[-size:]
