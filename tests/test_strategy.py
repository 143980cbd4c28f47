"""Node algorithms as ask/tell strategies (hevo/strategy.py): the paper's GA unchanged, CMA-ES beside it; novelty
search as a fitness option (hevo/novelty.py)."""

from __future__ import annotations

import numpy as np
import pytest

from hevo.config import ConfigError, load_node
from hevo.evaluate import GA, INIT, Subject, evaluate, generation_samples, keyed
from hevo.evolve import CheckpointError, RunState, evolve_run, prepare_output
from hevo.ga import initial_population, next_generation
from hevo.novelty import blend, grow_archive, novelty
from hevo.strategy import CMAES, PaperGA, strategy_for

NODE = """\
name: tl
task: turn-left
inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
hidden: 4
steps: 200
task_options: {{mazes: [leftturn0, leftturn1, leftturn7]}}
evolution: {{generations: {gens}, runs: 1, population: {pop}, samples: {samples}, seed: 3{extra}}}
"""


def node(tmp_path, gens=3, pop=16, samples=6, extra=""):
    p = tmp_path / "n.yaml"
    p.write_text(NODE.format(gens=gens, pop=pop, samples=samples, extra=extra))
    return load_node(p)


def test_the_ga_strategy_is_the_papers_ga_generation_by_generation(tmp_path):
    """evolve_run through the strategy gives what the paper's EA (hevo/ga.py) gives driven by hand, with the
    same keyed random streams: the results of hevo before strategies existed."""
    n = node(tmp_path)
    ev, sub = n.evolution, Subject.primitive(n)
    pop = initial_population(np.random.default_rng(keyed(ev.seed, INIT, 0)), ev.population, sub.genome_length)
    best = []
    for g in range(ev.generations):
        fit = evaluate(sub, pop, generation_samples(sub, 0, g)).fitness.mean(axis=1)
        best.append(fit.max())
        pop = next_generation(pop, fit, np.random.default_rng(keyed(ev.seed, GA, 0, g)), elites=ev.elites,
                              mutation_rate=ev.mutation_rate, mutation_sd=ev.mutation_sd)  # fmt: skip
    out = tmp_path / "out"
    prepare_output(n, out)
    state = evolve_run(sub, 0, out)
    assert np.array_equal(state.population, pop) and np.array_equal(state.history["best"], best)
    assert state.strategy == {}  # nothing beyond the population: a GA checkpoint has the keys it always had
    assert isinstance(strategy_for(ev), PaperGA)


def test_the_algorithm_enters_the_digest_only_when_it_is_not_the_ga(tmp_path):
    ga, explicit, cma = (
        node(tmp_path),
        node(tmp_path, extra=", algorithm: ga"),
        node(tmp_path, extra=", algorithm: cmaes"),
    )
    assert ga.digest() == explicit.digest() != cma.digest()
    assert isinstance(strategy_for(cma.evolution), CMAES)


def test_an_unknown_algorithm_is_refused_naming_the_key(tmp_path):
    with pytest.raises(ConfigError) as exc:
        node(tmp_path, extra=", algorithm: neat-ish")
    assert "algorithm" in str(exc.value) and "n.yaml" in str(exc.value)


def test_cmaes_keeps_its_genes_bounded_and_improves_on_a_turn(tmp_path):
    n = node(tmp_path, gens=12, pop=20, samples=8, extra=", algorithm: cmaes")
    out = tmp_path / "out"
    prepare_output(n, out)
    state = evolve_run(Subject.primitive(n), 0, out)
    assert state.population.shape == (20, Subject.primitive(n).genome_length)
    assert np.abs(state.population).max() <= 10.0
    h = state.history
    assert h["mean"][-3:].mean() > 1.5 * h["mean"][0]  # the distribution moved to better genomes
    assert h["best"].max() > h["best"][0]
    assert "cma" in state.strategy and state.strategy["cma"].dtype == np.uint8


def test_a_damaged_cmaes_state_is_one_clear_error(tmp_path):
    n = node(tmp_path, gens=1, extra=", algorithm: cmaes")
    out = tmp_path / "out"
    prepare_output(n, out)
    state = evolve_run(Subject.primitive(n), 0, out)
    ckpt = out / "run-00" / "checkpoint.npz"
    state.strategy["cma"] = state.strategy["cma"][: len(state.strategy["cma"]) // 2]  # saved with a fresh digest
    ckpt.unlink()
    state.save(ckpt)
    longer = n.model_copy(update={"evolution": n.evolution.model_copy(update={"generations": 2})})
    with pytest.raises(ConfigError, match="CMA-ES state"):
        evolve_run(Subject.primitive(longer), 0, out)
    edited = RunState.load(ckpt)
    np.savez(ckpt, **{**edited.arrays(), "digest": np.array("0" * 64)})  # edited after its digest
    with pytest.raises(CheckpointError, match="digest"):
        RunState.load(ckpt)


def test_novelty_is_the_mean_distance_to_the_k_nearest_others_and_the_archive():
    bc = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    assert novelty(bc, np.zeros((0, 2)), 1) == pytest.approx([1.0, 1.0, 2.0])
    assert novelty(bc, np.zeros((0, 2)), 2) == pytest.approx([2.0, 1.5, 2.5])
    archive = np.array([[3.0, 0.5]])  # beside the third
    assert novelty(bc, archive, 1) == pytest.approx([1.0, 1.0, 0.5])


def test_the_blend_scales_both_scores_and_the_archive_keeps_the_newest():
    fit, nov = np.array([0.0, 5.0, 10.0]), np.array([4.0, 2.0, 0.0])
    assert blend(fit, nov, 0.0) == pytest.approx([0.0, 0.5, 1.0])
    assert blend(fit, nov, 1.0) == pytest.approx([1.0, 0.5, 0.0])
    assert blend(fit, nov, 0.5) == pytest.approx([0.5, 0.5, 0.5])
    rows = np.arange(10.0).reshape(5, 2)
    grown = grow_archive(rows[:3], rows[3:], np.random.default_rng(0), rate=1.0, size=4)
    assert np.array_equal(grown, rows[1:])  # all added, the oldest dropped
    assert len(grow_archive(rows, rows, np.random.default_rng(0), rate=0.0, size=100)) == 5


def test_novelty_search_resumes_exactly_and_keeps_its_archive_in_the_checkpoint(tmp_path):
    extra = ", novelty: {weight: 0.5, k: 5, archive_rate: 0.2}"
    n = node(tmp_path, gens=4, extra=extra)
    assert n.digest() != node(tmp_path, gens=4).digest()
    full, part = tmp_path / "full", tmp_path / "part"
    prepare_output(n, full)
    a = evolve_run(Subject.primitive(n), 0, full)
    prepare_output(n, part)
    short = n.model_copy(update={"evolution": n.evolution.model_copy(update={"generations": 2})})
    evolve_run(Subject.primitive(short), 0, part)
    b = evolve_run(Subject.primitive(n), 0, part)
    assert np.array_equal(a.population, b.population) and np.array_equal(a.history["best"], b.history["best"])
    archive = RunState.load(full / "run-00" / "checkpoint.npz").strategy["novelty_archive"]
    assert archive.shape[1] == 2 * n.evolution.samples and 0 < len(archive) <= 4 * n.evolution.population
    assert np.array_equal(archive, b.strategy["novelty_archive"])
    # the novelty changed what was selected: the GA alone, the same seed, goes elsewhere
    plain = node(tmp_path, gens=4)
    prepare_output(plain, tmp_path / "plain")
    assert not np.array_equal(evolve_run(Subject.primitive(plain), 0, tmp_path / "plain").population, a.population)
