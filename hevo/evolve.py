"""Evolving one node: runs of the EA with a checkpoint every generation, resumable after a kill.

Layout of a node's result directory (docs/results.md):

    OUT/node.json               resolved config and its digest
    OUT/run-00/checkpoint.npz   the whole state after the last finished generation (the only source of truth)
    OUT/run-00/history.csv      per-generation fitness, derived from the checkpoint, for plotting

Every file is written to a temporary name and renamed into place, so a kill at any instant leaves either the
old or the new checkpoint.  Because every random stream is keyed by (run, generation, ...), resuming from the
checkpoint of generation g gives exactly the result of an uninterrupted run.
"""

from __future__ import annotations

import io
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hevo import __version__
from hevo.config import ConfigError, NodeConfig
from hevo.evaluate import GA, INIT, Subject, evaluate, generation_samples, keyed
from hevo.ga import initial_population, next_generation, seeded_population

HISTORY_FIELDS = ("best", "mean", "worst", "steps", "seconds")


def atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def pid_alive(pid: int) -> bool:
    """Whether process `pid` exists: signal 0 checks without sending; EPERM means it exists as another user."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_orphans(d: Path) -> None:
    """Delete the temporary files that writers killed mid-write (kill -9) left in `d`; a live writer's stay."""
    for tmp in d.glob(".*.tmp*"):
        pid = tmp.name.rpartition(".tmp")[2]
        if pid.isdigit() and not pid_alive(int(pid)):
            tmp.unlink(missing_ok=True)


@dataclass
class RunState:
    """Everything a run needs to continue: the population of the next generation and the history so far."""

    generation: int  # generations finished
    population: np.ndarray  # (P, L) to be evaluated next
    best_genome: np.ndarray  # best of the last finished generation
    best_fitness: float
    history: dict[str, np.ndarray]

    def save(self, path: Path) -> None:
        buf = io.BytesIO()
        np.savez(
            buf,
            generation=np.int64(self.generation),
            population=self.population,
            best_genome=self.best_genome,
            best_fitness=np.float64(self.best_fitness),
            **{f"history_{k}": v for k, v in self.history.items()},
        )
        atomic_write(path, buf.getvalue())

    @classmethod
    def load(cls, path: Path) -> RunState:
        with np.load(path, allow_pickle=False) as z:
            return cls(
                generation=int(z["generation"]),
                population=z["population"],
                best_genome=z["best_genome"],
                best_fitness=float(z["best_fitness"]),
                history={k: z[f"history_{k}"] for k in HISTORY_FIELDS},
            )

    def history_csv(self) -> bytes:
        h = self.history
        lines = ["generation," + ",".join(HISTORY_FIELDS)]
        for g in range(len(h["best"])):
            lines.append(
                f"{g},{h['best'][g]:.6f},{h['mean'][g]:.6f},{h['worst'][g]:.6f},"
                f"{int(h['steps'][g])},{h['seconds'][g]:.3f}"
            )
        return ("\n".join(lines) + "\n").encode()


def run_dir(out: Path, run: int) -> Path:
    return out / f"run-{run:02d}"


def prepare_output(node: NodeConfig, out: Path, digest: str | None = None, extra: dict | None = None) -> None:
    """Create OUT/node.json, or check that an existing OUT holds results of this same configuration.

    `digest` defaults to the config's own; a node in a tree also hashes in its children's results.
    """
    digest = digest or node.digest()
    out.mkdir(parents=True, exist_ok=True)
    remove_orphans(out)
    meta = out / "node.json"
    if meta.exists():
        try:
            old = json.loads(meta.read_text())["digest"]
        except (ValueError, KeyError):
            raise ConfigError(f"{meta}: not a hevo node.json; use another --out") from None
        if old != digest:
            raise ConfigError(
                f"{out} holds results of a different configuration of {node.name!r} (digest {old}, this one "
                f"{digest}); pass another --out to keep both"
            )
    record = {"hevo": __version__, "digest": digest, "config": node.resolved(), **(extra or {})}
    atomic_write(meta, (json.dumps(record, indent=2) + "\n").encode())


Progress = Callable[[int, int, RunState, float], None]  # run, generation, state, steps/s


def evolve_run(subject: Subject, run: int, out: Path, progress: Progress | None = None) -> RunState:
    """Run (or resume) run `run` of the subject's node up to `evolution.generations` generations."""
    ev = subject.config.evolution
    d = run_dir(out, run)
    d.mkdir(parents=True, exist_ok=True)
    remove_orphans(d)
    ckpt = d / "checkpoint.npz"
    if ckpt.exists():
        state = RunState.load(ckpt)
    else:
        rng = np.random.default_rng(keyed(ev.seed, INIT, run))
        if subject.start is None:
            pop = initial_population(rng, ev.population, subject.genome_length, ev.init_sd)
        else:
            pop = seeded_population(rng, subject.start, ev.population, ev.mutation_rate, ev.mutation_sd)
        state = RunState(0, pop, pop[0].copy(), float("-inf"), {k: np.zeros(0) for k in HISTORY_FIELDS})
    while state.generation < ev.generations:
        g = state.generation
        t0 = time.perf_counter()
        batch = generation_samples(subject, run, g)
        result = evaluate(subject, state.population, batch)
        fit = result.fitness.mean(axis=1)
        rng = np.random.default_rng(keyed(ev.seed, GA, run, g))
        best = int(np.argmax(fit))
        new_pop = next_generation(
            state.population,
            fit,
            rng,
            elites=ev.elites,
            mutation_rate=ev.mutation_rate,
            mutation_sd=ev.mutation_sd,
        )
        dt = time.perf_counter() - t0
        row = {
            "best": fit[best],
            "mean": fit.mean(),
            "worst": fit.min(),
            "steps": result.steps,
            "seconds": dt,
        }
        state = RunState(
            generation=g + 1,
            population=new_pop,
            best_genome=state.population[best].copy(),
            best_fitness=float(fit[best]),
            history={k: np.append(state.history[k], row[k]) for k in HISTORY_FIELDS},
        )
        state.save(ckpt)
        atomic_write(d / "history.csv", state.history_csv())
        if progress:
            progress(run, g + 1, state, result.steps / dt if dt > 0 else 0.0)
    return state


def load_run(out: Path, run: int) -> RunState | None:
    ckpt = run_dir(out, run) / "checkpoint.npz"
    return RunState.load(ckpt) if ckpt.exists() else None
