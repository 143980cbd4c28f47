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

import hashlib
import io
import json
import os
import shutil
import struct
import sys
import time
import zipfile
import zlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hevo import __version__
from hevo.config import ConfigError, NodeConfig
from hevo.evaluate import GA, INIT, NOVELTY, Subject, evaluate, generation_samples, keyed
from hevo.files import atomic_write, pid_alive
from hevo.novelty import behaviours, blend, grow_archive, novelty
from hevo.strategy import strategy_for

HISTORY_FIELDS = ("best", "mean", "worst", "steps", "seconds")
# what np.load raises on damaged bytes (a flipped zip header asks for an unknown zip version or an encryption
# password: NotImplementedError and RuntimeError), beside CheckpointError's own checks
UNREADABLE = (OSError, ValueError, TypeError, OverflowError, EOFError, KeyError, IndexError, RuntimeError,
              zipfile.BadZipFile, zlib.error, struct.error)  # fmt: skip
ARCHIVE = "novelty_archive"  # the novelty archive's key in a run's state (hevo/novelty.py)
STRATEGY = "strategy_"  # prefix of the keys holding a strategy's state beyond its population (hevo/strategy.py)
CHECKPOINT_KEYS = ("generation", "population", "best_genome", "best_fitness", *(f"history_{k}" for k in HISTORY_FIELDS))


class CheckpointError(ConfigError):
    """A checkpoint that cannot be trusted: unreadable, incomplete, or not this node's."""


def remove_orphans(d: Path) -> None:
    """Delete the temporary files that writers killed mid-write (kill -9) left in `d`; a live writer's stay."""
    for tmp in d.glob(".*.tmp*"):
        pid = tmp.name.rpartition(".tmp")[2]
        if pid.isdigit() and not pid_alive(int(pid)):
            tmp.unlink(missing_ok=True)


MIN_FREE_BYTES = 16 << 20  # a node's checkpoints and results take far less; below this a disk is full


def check_writable(d: Path, what: str) -> None:
    """Fail now, not after hours of evolution, if `what` cannot be written into `d`."""
    try:
        d.mkdir(parents=True, exist_ok=True)
        probe = d / f".hevo-probe.tmp{os.getpid()}"
        probe.write_bytes(b"probe")
        probe.unlink()
        free = shutil.disk_usage(d).free
    except OSError as exc:
        raise ConfigError(f"{d}: cannot write {what} there ({exc.strerror or exc})") from None
    if free < MIN_FREE_BYTES:
        raise ConfigError(f"{d}: only {free >> 20} MB free, too little to write {what}; free some space first")


@contextmanager
def run_lock(out: Path) -> Iterator[None]:
    """One `hevo evolve` at a time on a run directory: OUT/.lock holds its pid (`hevo status` shows the node
    running); a lock left by a process that no longer exists is taken over."""
    lock = out / ".lock"
    while True:
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            break
        except FileExistsError:
            try:
                text = lock.read_text().strip()
                age = time.time() - lock.stat().st_mtime
            except FileNotFoundError:
                continue
            pid = int(text) if text.isdigit() else 0
            if (pid and pid_alive(pid)) or (not pid and age < 5.0):  # alive, or being written this instant
                raise ConfigError(
                    f"{out}: another hevo evolve (pid {pid or '?'}) is evolving this node; wait for it, or stop it "
                    f"(remove {lock} if no such process is running)"
                ) from None
            lock.unlink(missing_ok=True)
    with os.fdopen(fd, "w") as f:
        f.write(str(os.getpid()))
    try:
        yield
    finally:
        lock.unlink(missing_ok=True)


def _digest(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        h.update(f"{k}:{a.dtype.str}:{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


@dataclass
class RunState:
    """Everything a run needs to continue: the population of the next generation and the history so far."""

    generation: int  # generations finished
    population: np.ndarray  # (P, L) to be evaluated next
    best_genome: np.ndarray  # best of the last finished generation
    best_fitness: float
    history: dict[str, np.ndarray]
    strategy: dict[str, np.ndarray] = field(default_factory=dict)  # the strategy's state beyond the population

    def arrays(self) -> dict[str, np.ndarray]:
        return dict(
            generation=np.int64(self.generation),
            population=np.asarray(self.population, dtype=np.float64),
            best_genome=np.asarray(self.best_genome, dtype=np.float64),
            best_fitness=np.float64(self.best_fitness),
            **{f"history_{k}": np.asarray(self.history[k], dtype=np.float64) for k in HISTORY_FIELDS},
            **{f"{STRATEGY}{k}": v for k, v in self.strategy.items()},
        )

    def strategy_state(self) -> dict[str, np.ndarray]:
        return {"population": self.population, **self.strategy}

    def save(self, path: Path) -> None:
        arrays = self.arrays()
        buf = io.BytesIO()
        np.savez_compressed(buf, digest=np.array(_digest(arrays)), **arrays)
        if path.is_file():  # the previous checkpoint stays beside it (load_run falls back on it), copied so that
            atomic_write(previous(path), path.read_bytes())  # a checkpoint is in place at every instant
        atomic_write(path, buf.getvalue())

    @classmethod
    def load(cls, path: Path, population: int | None = None, genes: int | None = None) -> RunState:
        """Read and check a checkpoint: every key, consistent shapes, finite genomes, a history as long as the
        generations it claims; with `population`/`genes`, the node's own sizes."""
        try:
            with np.load(path, allow_pickle=False) as z:
                missing = [k for k in CHECKPOINT_KEYS if k not in z.files]
                if missing:
                    raise CheckpointError(f"{path}: not a complete checkpoint (missing {', '.join(missing)})")
                state = cls(
                    generation=int(z["generation"]),
                    population=np.asarray(z["population"], dtype=np.float64),
                    best_genome=np.asarray(z["best_genome"], dtype=np.float64),
                    best_fitness=float(z["best_fitness"]),
                    history={k: np.asarray(z[f"history_{k}"], dtype=np.float64) for k in HISTORY_FIELDS},
                    strategy={k.removeprefix(STRATEGY): z[k] for k in z.files if k.startswith(STRATEGY)},
                )
                # hevo 0.2 on: a digest of the content, so an edited value is not trusted (zip's CRC catches
                # damaged bytes, not a rewritten file); older checkpoints have none and are checked as before
                keys = [*CHECKPOINT_KEYS, *(k for k in z.files if k.startswith(STRATEGY))]
                if "digest" in z.files and str(z["digest"]) != _digest({k: z[k] for k in keys}):
                    raise CheckpointError(f"{path}: its content does not match its digest (edited or rewritten)")
        except CheckpointError:
            raise
        except UNREADABLE as exc:
            raise CheckpointError(f"{path}: unreadable checkpoint ({type(exc).__name__}: {exc})") from None
        if problem := state.problem(population, genes):
            raise CheckpointError(f"{path}: {problem}")
        return state

    def problem(self, population: int | None, genes: int | None) -> str | None:
        """What makes this state untrustworthy, or None."""
        pop, best = self.population, self.best_genome
        if pop.ndim != 2 or best.ndim != 1 or best.shape[0] != pop.shape[1]:
            return f"population {pop.shape} and best genome {best.shape} do not fit together"
        if population is not None and pop.shape[0] != population:
            return f"a population of {pop.shape[0]}, the node evolves {population}"
        if genes is not None and pop.shape[1] != genes:
            return f"genomes of {pop.shape[1]} genes, the node's network has {genes}"
        if not (np.isfinite(pop).all() and np.isfinite(best).all()):
            return "genomes that are not finite numbers"
        if self.generation < 0 or any(len(v) != self.generation for v in self.history.values()):
            return f"generation {self.generation} with a history of {len(self.history['best'])} generations"
        if self.generation > 0 and not np.isfinite(self.best_fitness):
            return "a best fitness that is not a finite number"
        return None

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


def previous(ckpt: Path) -> Path:
    return ckpt.with_name("checkpoint.prev.npz")


def read_node_json(out: Path) -> dict:
    """OUT/node.json as prepare_output wrote it: a JSON object with the digest and the resolved config."""
    meta = out / "node.json"
    if not meta.is_file():
        raise ConfigError(f"{out}: no node.json here; expected a run directory of `hevo evolve`")
    try:
        record = json.loads(meta.read_bytes())
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{meta}: not a hevo node.json ({type(exc).__name__}); use another directory") from None
    if not (isinstance(record, dict) and isinstance(record.get("digest"), str) and isinstance(record.get("config"),
            dict)):  # fmt: skip
        raise ConfigError(f"{meta}: not a hevo node.json (expected an object with digest and config)")
    return record


def prepare_output(node: NodeConfig, out: Path, digest: str | None = None, extra: dict | None = None) -> None:
    """Create OUT/node.json, or check that an existing OUT holds results of this same configuration.

    `digest` defaults to the config's own; a node in a tree also hashes in its children's results.
    """
    digest = digest or node.digest()
    out.mkdir(parents=True, exist_ok=True)
    remove_orphans(out)
    meta = out / "node.json"
    if meta.exists():
        old = read_node_json(out)["digest"]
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
    spec = subject.config
    strategy = strategy_for(ev, len(spec.inputs), spec.n_outputs, spec.hidden)
    state = load_run(out, run, ev.population, subject.genome_length)
    if state is None:
        st = strategy.init(np.random.default_rng(keyed(ev.seed, INIT, run)), subject.genome_length, subject.start)
        pop = st.pop("population")
        state = RunState(0, pop, pop[0].copy(), float("-inf"), {k: np.zeros(0) for k in HISTORY_FIELDS}, st)
    while state.generation < ev.generations:
        g = state.generation
        t0 = time.perf_counter()
        batch = generation_samples(subject, run, g)
        pop = strategy.ask(state.strategy_state())
        result = evaluate(subject, pop, batch)
        fit = result.fitness.mean(axis=1)
        best = int(np.argmax(fit))
        score, archive = fit, None
        if ev.novelty is not None:  # selection by novelty; the run still records the task's fitness
            bc = behaviours(result.outcomes, len(pop))
            archive = state.strategy.get(ARCHIVE, np.zeros((0, bc.shape[1])))
            score = blend(fit, novelty(bc, archive, ev.novelty.k), ev.novelty.weight)
            archive = grow_archive(archive, bc, np.random.default_rng(keyed(ev.seed, NOVELTY, run, g)),
                                   ev.novelty.archive_rate, ev.novelty.archive_size)  # fmt: skip
        st = strategy.tell(state.strategy_state(), score, np.random.default_rng(keyed(ev.seed, GA, run, g)))
        if archive is not None:
            st[ARCHIVE] = archive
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
            population=st.pop("population"),
            best_genome=pop[best].copy(),
            best_fitness=float(fit[best]),
            history={k: np.append(state.history[k], row[k]) for k in HISTORY_FIELDS},
            strategy=st,
        )
        state.save(ckpt)
        atomic_write(d / "history.csv", state.history_csv())
        if progress:
            progress(run, g + 1, state, result.steps / dt if dt > 0 else 0.0)
    return state


def load_run(out: Path, run: int, population: int | None = None, genes: int | None = None) -> RunState | None:
    """A run's last good checkpoint (None: it has not finished a generation).  A damaged last checkpoint is
    reported and the previous one (a generation earlier) used; with none good, a CheckpointError says what to do."""
    d = run_dir(out, run)
    ckpt = d / "checkpoint.npz"
    errors = []
    for p in (ckpt, previous(ckpt)):
        if not p.exists():
            continue
        if not p.is_file():  # nothing could be written there either
            raise CheckpointError(f"{p}: not a file, where the run's checkpoint goes; remove it")
        try:
            state = RunState.load(p, population, genes)
        except CheckpointError as exc:
            errors.append(str(exc))
            continue
        if errors:
            print(f"warning: {errors[0]}; resuming from {p.name} (generation {state.generation})", file=sys.stderr)
        return state
    if errors:
        raise CheckpointError(f"{errors[0]}; no earlier good checkpoint: remove {d} to start this run again")
    return None
