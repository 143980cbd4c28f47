"""The generational EA as the paper's code ran it (docs/controller.md).

Elitism (the best `elites` copied unchanged), the remaining slots filled round-robin with mutants of the
elites, gene-wise Gaussian mutation with probability p, mutated genes clamped to [-10, 10]; no crossover.
Initial genes are `init_sd * N(0, 1)` and are *not* clamped.  Incremental evolution starts instead from one
evolved genome and mutants of it (`seeded_population`).
"""

from __future__ import annotations

import numpy as np

from hevo.controller.ctrnn import GENE_MAX, GENE_MIN


def initial_population(rng: np.random.Generator, size: int, genes: int, init_sd: float = 2.0) -> np.ndarray:
    return init_sd * rng.standard_normal((size, genes))


def seeded_population(
    rng: np.random.Generator, genome: np.ndarray, size: int, mutation_rate: float = 0.1, mutation_sd: float = 1.0
) -> np.ndarray:
    """`genome` itself first, then `size - 1` mutants of it, as if it were the only elite of a generation."""
    pop = np.repeat(np.asarray(genome, dtype=np.float64)[None], size, axis=0)
    return next_generation(pop, np.zeros(size), rng, elites=1, mutation_rate=mutation_rate, mutation_sd=mutation_sd)


def rank(fitness: np.ndarray) -> np.ndarray:
    """Indices from best to worst; ties keep population order (stable), so selection is reproducible."""
    return np.argsort(-np.asarray(fitness), kind="stable")


def next_generation(
    population: np.ndarray,
    fitness: np.ndarray,
    rng: np.random.Generator,
    *,
    elites: int = 5,
    mutation_rate: float = 0.1,
    mutation_sd: float = 1.0,
) -> np.ndarray:
    """Elites first (best first), then mutant i of elite i mod `elites` for the remaining slots."""
    n, genes = population.shape
    best = population[rank(fitness)[:elites]]
    parents = best[np.arange(n - elites) % elites]
    mask = rng.random(parents.shape) < mutation_rate
    delta = rng.standard_normal(parents.shape) * mutation_sd
    mutants = np.where(mask, np.clip(parents + delta, GENE_MIN, GENE_MAX), parents)
    return np.concatenate([best, mutants])
