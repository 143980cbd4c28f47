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
"""

from __future__ import annotations

import pickle
import warnings
from dataclasses import dataclass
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
    try:
        return pickle.loads(np.asarray(blob, dtype=np.uint8).tobytes())
    except Exception as exc:  # noqa: BLE001 - any damage to the bytes is one error for the user
        raise ConfigError(f"a CMA-ES state that cannot be read back ({type(exc).__name__})") from None


def strategy_for(ev: Evolution) -> Strategy:
    if ev.algorithm == "cmaes":
        return CMAES(ev.population, ev.init_sd)
    return PaperGA(ev.population, ev.elites, ev.mutation_rate, ev.mutation_sd, ev.init_sd)
