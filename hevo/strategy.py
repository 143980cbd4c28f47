"""Node algorithms as ask/tell strategies over an explicit state, so that `evolve_run` drives any of them and
a run resumes exactly from the checkpoint of its last generation.

A strategy's state is a dict of numpy arrays, written into the run's checkpoint (docs/results.md); its
`population` entry is the generation to evaluate next.  Every random draw of a generation is made in `tell`,
from the generator evolve_run keys by (seed, run, generation); `ask` only reads the state.  So a run killed
after any generation continues as if it had not been.

    ga      the paper's generational EA (hevo/ga.py): its state is the population alone, so its checkpoints
            and results are those of hevo before strategies existed
    cmaes   CMA-ES (Hansen's `cma` package) over the same genome, genes bounded to [-10, 10], the population
            size the node's `population`, the first generation drawn around 0 (or the `start_from` genome)
            with step size `init_sd`
    neat    NEAT (Stanley & Miikkulainen 2002) as neat-python 2 runs it, with the parameter values of the NEAT
            paper where neat-python has the parameter (NEAT_CONFIG); genomes are encoded for the kernels by
            hevo/controller/neat_net.py, and the whole neat-python state (genomes, species, innovation and
            node counters) is pickled into the checkpoint
"""

from __future__ import annotations

import pickle
import random
import tempfile
import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import count
from pathlib import Path
from typing import Protocol

import numpy as np

from hevo.config import ConfigError, Evolution
from hevo.controller.ctrnn import GENE_MAX, GENE_MIN
from hevo.ga import initial_population, next_generation, seeded_population

State = dict[str, np.ndarray]


class Strategy(Protocol):
    def init(self, rng: np.random.Generator, genes: int, start: np.ndarray | None) -> State:
        """The state before the first generation (`start`: a genome to evolve from, or None)."""
        ...

    def ask(self, state: State) -> np.ndarray:
        """The (population x genes) genomes to evaluate next."""
        ...

    def tell(self, state: State, fitness: np.ndarray, rng: np.random.Generator) -> State:
        """The state after the asked genomes scored `fitness` (higher is better)."""
        ...


@dataclass(frozen=True)
class PaperGA:
    """The paper's EA: elites kept, the rest mutants of them (hevo/ga.py)."""

    size: int
    elites: int
    mutation_rate: float
    mutation_sd: float
    init_sd: float

    def init(self, rng: np.random.Generator, genes: int, start: np.ndarray | None) -> State:
        if start is None:
            return {"population": initial_population(rng, self.size, genes, self.init_sd)}
        return {"population": seeded_population(rng, start, self.size, self.mutation_rate, self.mutation_sd)}

    def ask(self, state: State) -> np.ndarray:
        return state["population"]

    def tell(self, state: State, fitness: np.ndarray, rng: np.random.Generator) -> State:
        pop = next_generation(state["population"], fitness, rng, elites=self.elites,
                              mutation_rate=self.mutation_rate, mutation_sd=self.mutation_sd)  # fmt: skip
        return {"population": pop}


class _Normal:
    """cma's source of normal draws, pointed at the generation's generator before each ask (cma otherwise
    draws from numpy's global state, which a resumed run would not have)."""

    def __init__(self) -> None:
        self.rng: np.random.Generator | None = None

    def __call__(self, *shape: int) -> np.ndarray:
        assert self.rng is not None, "cma drew outside a generation"
        return self.rng.standard_normal(shape)

    def __getstate__(self) -> dict:
        return {"rng": None}  # the generator is the generation's, never carried in a checkpoint


@dataclass(frozen=True)
class CMAES:
    """CMA-ES with the cma package's default parameters for the population size; its whole state (mean, step
    size, covariance, evolution paths) is the pickled CMAEvolutionStrategy, kept in the checkpoint."""

    size: int
    init_sd: float

    def init(self, rng: np.random.Generator, genes: int, start: np.ndarray | None) -> State:
        import cma

        mean = np.zeros(genes) if start is None else np.clip(np.asarray(start, dtype=np.float64), GENE_MIN, GENE_MAX)
        opts = {"popsize": self.size, "bounds": [GENE_MIN, GENE_MAX], "randn": _Normal(), "verbose": -9,
                "seed": 1, "maxiter": np.inf, "tolfun": 0, "tolfunhist": 0, "tolx": 0, "tolstagnation": np.inf,
                "tolflatfitness": np.inf, "tolconditioncov": np.inf}  # fmt: skip
        with warnings.catch_warnings():  # cma warns of a sigma0 small beside the bounds: it is the node's choice
            warnings.simplefilter("ignore")
            es = cma.CMAEvolutionStrategy(mean, max(self.init_sd, 1e-6), opts)
        return self._ask(es, rng)

    def ask(self, state: State) -> np.ndarray:
        return state["population"]

    def tell(self, state: State, fitness: np.ndarray, rng: np.random.Generator) -> State:
        if "cma" not in state:
            raise ConfigError("a CMA-ES run's checkpoint without its CMA-ES state (strategy_cma)")
        es = load_cma(state["cma"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            es.tell(list(state["population"]), list(-np.asarray(fitness, dtype=np.float64)))  # cma minimises
        return self._ask(es, rng)

    @staticmethod
    def _ask(es, rng: np.random.Generator) -> State:
        es.opts["randn"].rng = rng
        pop = np.array(es.ask(), dtype=np.float64)
        es.opts["randn"].rng = None
        return {"population": pop, "cma": np.frombuffer(pickle.dumps(es, protocol=4), dtype=np.uint8).copy()}


def load_cma(blob: np.ndarray):
    """The CMAEvolutionStrategy a checkpoint holds (checked against the checkpoint's digest before this)."""
    return _unpickle(blob, "CMA-ES")


# Stanley & Miikkulainen (2002), §4.1: c1 = c2 = 1, c3 = 0.4, delta_t = 3; a species that has not improved in
# 15 generations stops reproducing; each species' champion is copied unchanged; 80 % of offspring have their
# weights mutated, 90 % of those perturbed and 10 % replaced; new node 0.03, new link 0.05 (small populations);
# recurrent links allowed.  neat-python has no interspecies mating, no mutation-only offspring and no
# inherited-disabled rule; its sigmoid is 1 / (1 + exp(-5 x)), the NEAT paper's exp(-4.9 x).  The rest are
# neat-python's documented example values.
NEAT_CONFIG = """
[NEAT]
fitness_criterion = max
fitness_threshold = 1e30
no_fitness_termination = true
reset_on_extinction = true
pop_size = {size}

[DefaultGenome]
num_inputs = {inputs}
num_outputs = {outputs}
num_hidden = 0
feed_forward = false
initial_connection = full_direct
compatibility_disjoint_coefficient = 1.0
compatibility_weight_coefficient = 0.4
conn_add_prob = 0.05
conn_delete_prob = 0.0
node_add_prob = 0.03
node_delete_prob = 0.0
single_structural_mutation = false
structural_mutation_surer = default
activation_default = sigmoid
activation_mutate_rate = 0.0
activation_options = sigmoid
aggregation_default = sum
aggregation_mutate_rate = 0.0
aggregation_options = sum
bias_init_mean = 0.0
bias_init_stdev = 1.0
bias_init_type = gaussian
bias_max_value = 30.0
bias_min_value = -30.0
bias_mutate_power = 0.5
bias_mutate_rate = 0.72
bias_replace_rate = 0.08
response_init_mean = 1.0
response_init_stdev = 0.0
response_init_type = gaussian
response_max_value = 1.0
response_min_value = 1.0
response_mutate_power = 0.0
response_mutate_rate = 0.0
response_replace_rate = 0.0
weight_init_mean = 0.0
weight_init_stdev = 1.0
weight_init_type = gaussian
weight_max_value = 30.0
weight_min_value = -30.0
weight_mutate_power = 0.5
weight_mutate_rate = 0.72
weight_replace_rate = 0.08
enabled_default = true
enabled_mutate_rate = 0.01
enabled_rate_to_true_add = 0.0
enabled_rate_to_false_add = 0.0

[DefaultSpeciesSet]
compatibility_threshold = 3.0

[DefaultStagnation]
species_fitness_func = max
max_stagnation = 15
species_elitism = 1

[DefaultReproduction]
elitism = 1
survival_threshold = 0.2
min_species_size = 2
"""


def neat_config(size: int, inputs: int, outputs: int):
    """A fresh neat-python Config for a population of `size` networks (it reads its configuration from a file;
    neat-python keeps its counters in the config, so each call gets its own)."""
    import neat

    text = NEAT_CONFIG.format(size=size, inputs=inputs, outputs=outputs)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "neat.ini"
        path.write_text(text)
        return neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                           neat.DefaultStagnation, str(path))  # fmt: skip


@contextmanager
def _python_random(rng: np.random.Generator):
    """neat-python draws from Python's global `random`: seeded from the generation's generator for the call,
    then given back as it was."""
    saved = random.getstate()
    random.seed(int(rng.integers(2**63)))
    try:
        yield
    finally:
        random.setstate(saved)


@dataclass(frozen=True)
class NEAT:
    """NEAT over networks of `inputs` and `outputs` that may grow up to `hidden` neurons and `max_links`
    links (hevo/controller/neat_net.py); a genome grown beyond them scores the generation's lowest fitness."""

    size: int
    inputs: int
    outputs: int
    hidden: int
    max_links: int

    def init(self, rng: np.random.Generator, genes: int, start: np.ndarray | None) -> State:
        import neat

        if start is not None:
            raise ConfigError("a NEAT node cannot start from another node's genome (start_from)")
        cfg = neat_config(self.size, self.inputs, self.outputs)
        with _python_random(rng):
            repro = _reproduction(cfg)
            population = repro.create_new(cfg.genome_type, cfg.genome_config, self.size)
            species = cfg.species_set_type(cfg.species_set_config, neat.reporting.ReporterSet())
            species.speciate(cfg, population, 0)
        return self._state(cfg, population, species, repro.innovation_tracker, 0)

    def ask(self, state: State) -> np.ndarray:
        return state["population"]

    def tell(self, state: State, fitness: np.ndarray, rng: np.random.Generator) -> State:
        cfg, population, species, repro, generation = self.restore(state)
        f = np.asarray(fitness, dtype=np.float64)
        over = np.asarray(state["overflow"], dtype=bool)
        if over.any() and not over.all():
            f = np.where(over, f[~over].min(), f)
        for g, v in zip(population.values(), f, strict=True):
            g.fitness = float(v)
        with _python_random(rng):
            population = repro.reproduce(cfg, species, self.size, generation)
            if not species.species:  # every species stagnated: start again, as neat-python's reset_on_extinction
                population = repro.create_new(cfg.genome_type, cfg.genome_config, self.size)
            species.speciate(cfg, population, generation)
        return self._state(cfg, population, species, repro.innovation_tracker, generation + 1)

    def restore(self, state: State):
        """neat-python's objects as the state left them: config, genomes, species, reproduction, generation."""
        import neat

        if "neat" not in state:
            raise ConfigError("a NEAT run's checkpoint without its NEAT state (strategy_neat)")
        cfg = neat_config(self.size, self.inputs, self.outputs)
        saved = _unpickle(state["neat"], "NEAT")
        cfg.genome_config.node_indexer = None if saved["next_node"] is None else count(saved["next_node"])
        cfg.genome_config.innovation_tracker = saved["tracker"]
        species = saved["species"]
        species.indexer = count(saved["next_species"])
        species.reporters = neat.reporting.ReporterSet()
        repro = _reproduction(cfg)
        repro.genome_indexer = count(saved["next_genome"])
        repro.innovation_tracker = saved["tracker"]
        return cfg, saved["population"], species, repro, saved["generation"]

    def _state(self, cfg, population: dict, species, tracker, generation: int) -> State:
        from hevo.controller.neat_net import empty_vector, encode

        rows, over = [], []
        for g in population.values():
            v = encode(g, cfg.genome_config, self.hidden, self.max_links)
            over.append(v is None)
            rows.append(empty_vector(self.outputs, self.hidden, self.max_links) if v is None else v)
        ind = cfg.genome_config.node_indexer
        next_species = next(species.indexer)
        species.indexer = None  # counters are kept as numbers: itertools.count does not pickle on every Python
        blob = {"population": population, "species": species, "tracker": tracker, "generation": generation,
                "next_genome": max(population) + 1, "next_species": next_species,
                "next_node": None if ind is None else next(ind)}  # fmt: skip
        return {"population": np.array(rows), "overflow": np.array(over),
                "neat": np.frombuffer(pickle.dumps(blob, protocol=4), dtype=np.uint8).copy()}  # fmt: skip


def _reproduction(cfg):
    """neat-python's reproduction (with its stagnation): rebuilt each generation, its counters set from the state."""
    import neat

    stagnation = cfg.stagnation_type(cfg.stagnation_config, neat.reporting.ReporterSet())
    return cfg.reproduction_type(cfg.reproduction_config, neat.reporting.ReporterSet(), stagnation)


def _unpickle(blob: np.ndarray, what: str):
    try:
        return pickle.loads(np.asarray(blob, dtype=np.uint8).tobytes())
    except Exception as exc:  # noqa: BLE001 - any damage to the bytes is one error for the user
        raise ConfigError(f"a {what} state that cannot be read back ({type(exc).__name__})") from None


def strategy_for(ev: Evolution, inputs: int = 0, outputs: int = 0, hidden: int = 0) -> Strategy:
    if ev.algorithm == "neat":
        return NEAT(ev.population, inputs, outputs, hidden, ev.neat.max_links)
    if ev.algorithm == "cmaes":
        return CMAES(ev.population, ev.init_sd)
    return PaperGA(ev.population, ev.elites, ev.mutation_rate, ev.mutation_sd, ev.init_sd)
