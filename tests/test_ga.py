import numpy as np
import pytest

from hevo.ga import initial_population, next_generation, rank


def test_initial_genes_are_2N01_unclamped():
    pop = initial_population(np.random.default_rng(0), 2000, 202)
    assert pop.std() == pytest.approx(2.0, rel=0.01)
    assert abs(pop.mean()) < 0.01


def test_elites_copied_and_round_robin_mutants():
    rng = np.random.default_rng(1)
    pop = rng.normal(size=(100, 50))
    fit = rng.random(100)
    new = next_generation(pop, fit, np.random.default_rng(2))
    order = rank(fit)
    assert np.array_equal(new[:5], pop[order[:5]])
    # mutant i descends from elite i mod 5: most of its genes equal that parent's
    for i in range(95):
        parent = pop[order[i % 5]]
        assert np.mean(new[5 + i] == parent) > 0.6


def test_mutation_statistics():
    pop = np.zeros((100, 2000))
    fit = np.arange(100.0)
    new = next_generation(pop, fit, np.random.default_rng(3), mutation_rate=0.1, mutation_sd=1.0)
    mutants = new[5:]
    changed = mutants != 0
    assert changed.mean() == pytest.approx(0.1, abs=0.005)
    assert mutants[changed].std() == pytest.approx(1.0, rel=0.02)


def test_mutated_genes_are_clamped_unmutated_are_not():
    pop = np.full((10, 1000), 9.9)
    pop[:, :500] = 25.0  # out of range (as initial genes may be)
    new = next_generation(pop, np.arange(10.0), np.random.default_rng(4), elites=2, mutation_rate=0.5)
    mutants = new[2:]
    moved = mutants != pop[:8]
    assert mutants[moved].max() <= 10.0 and mutants[moved].min() >= -10.0
    assert np.all(mutants[~moved & (pop[:8] == 25.0)] == 25.0)


def test_ties_are_broken_by_position():
    assert list(rank(np.array([1.0, 3.0, 3.0, 2.0]))) == [1, 2, 3, 0]
