"""Post-evaluation (paper §4): the best genome of each run over N samples of every environment configuration."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from hevo.config import ConfigError, NodeConfig
from hevo.evaluate import Subject, evaluate, posteval_samples
from hevo.evolve import load_run, read_node_json
from hevo.files import atomic_write, dumps


@dataclass
class RunScore:
    run: int
    generation: int
    solve_rate: float
    fitness_mean: float
    fitness_sd: float
    per_config_solve_rate: list[float]
    per_config_fitness: list[float]
    crossings_mean: float
    fresh_solve_rate: float  # on the fresh samples, which selection never sees
    fresh_fitness_mean: float
    milestone_rates: list[float]  # share of the samples past each of the task's milestones (the rescue's phases)
    fresh_milestone_rates: list[float]
    genome: list[float]  # the run's best genome, the one scored: a reference node may reuse it (docs/tree.md)


def milestone_rates(phase: np.ndarray, milestones: tuple[str, ...]) -> list[float]:
    """Of samples that ended in `phase`, the share past each milestone: milestone k is phase k + 1 reached."""
    return [float((phase >= k + 1).mean()) for k in range(len(milestones))]


def load_node_dir(out: Path) -> NodeConfig:
    try:
        node = NodeConfig.model_validate(read_node_json(out)["config"])
        node.make_task()  # its task options, mazes and sensor table too
    except ValueError as exc:  # pydantic's ValidationError, MazeFileError, TableError
        raise ConfigError(f"{out / 'node.json'}: its config is not a valid node ({exc})") from None
    return node


def posteval(out: Path, samples: int | None = None) -> dict:
    """Post-evaluate the runs of a stand-alone node's result directory (the --out of `hevo evolve NODE.yaml`)."""
    if "tree" in read_node_json(out):
        raise ConfigError(f"{out} belongs to a tree; `hevo posteval TREE.yaml --node NODE` scores its runs so far")
    return posteval_subject(Subject.primitive(load_node_dir(out)), out, samples)


def posteval_subject(subject: Subject, out: Path, samples: int | None = None, runs: list[int] | None = None) -> dict:
    """Score `runs` (default: every finished-or-not run in `out`) on the post-evaluation samples, select the
    best, and score every run again on a fresh set of as many samples from another stream (the figures to
    report: paper §4's post-evaluation, without the selection's optimism); write OUT/posteval.json."""
    node, task = subject.config, subject.task
    per_config = samples if samples is not None else node.posteval.samples
    if runs is None:
        runs = sorted(int(p.name[4:]) for p in out.glob("run-[0-9][0-9]") if (p / "checkpoint.npz").exists())
    if not runs:
        raise ConfigError(f"{out}: no run has finished a generation yet; run `hevo evolve` first")
    batch = posteval_samples(subject, per_config)
    states = [load_run(out, r, node.evolution.population, subject.genome_length) for r in runs]
    genomes = np.stack([s.best_genome for s in states])
    ev = evaluate(subject, genomes, batch)
    fresh = evaluate(subject, genomes, posteval_samples(subject, per_config, fresh=True))
    scores = []
    n = batch.size  # outcomes are genome-major: genome i's samples are rows i * n to (i + 1) * n
    for i, (r, s) in enumerate(zip(runs, states, strict=True)):
        per_cfg = [float(ev.solved[i, batch.cfg == c].mean()) for c in task.posteval_configs]
        per_cfg_fit = [float(ev.fitness[i, batch.cfg == c].mean()) for c in task.posteval_configs]
        scores.append(
            RunScore(
                run=r,
                generation=s.generation,
                solve_rate=float(ev.solved[i].mean()),
                fitness_mean=float(ev.fitness[i].mean()),
                fitness_sd=float(ev.fitness[i].std()),
                per_config_solve_rate=per_cfg,
                per_config_fitness=per_cfg_fit,
                crossings_mean=float(ev.outcomes.crossings[i * n : (i + 1) * n].mean()),
                fresh_solve_rate=float(fresh.solved[i].mean()),
                fresh_fitness_mean=float(fresh.fitness[i].mean()),
                milestone_rates=milestone_rates(ev.outcomes.phase[i * n : (i + 1) * n], task.milestones),
                fresh_milestone_rates=milestone_rates(fresh.outcomes.phase[i * n : (i + 1) * n], task.milestones),
                genome=s.best_genome.tolist(),
            )
        )
    if task.select_by == "fitness":
        best = max(scores, key=lambda s: (s.fitness_mean, s.solve_rate))
    else:
        best = max(scores, key=lambda s: (s.solve_rate, s.fitness_mean))
    result = {
        "node": node.name,
        "task": node.task,
        "samples_per_config": per_config,
        "configs": len(task.posteval_configs),
        "posteval_configs": task.posteval_configs,
        "select_by": task.select_by,
        "runs": [asdict(s) for s in scores],
        "best_run": best.run,
        "best_solve_rate": best.solve_rate,
        "mean_solve_rate": float(np.mean([s.solve_rate for s in scores])),
        "best_fitness": best.fitness_mean,
        "mean_fitness": float(np.mean([s.fitness_mean for s in scores])),
        "fresh_best_solve_rate": best.fresh_solve_rate,
        "fresh_mean_solve_rate": float(np.mean([s.fresh_solve_rate for s in scores])),
        "fresh_best_fitness": best.fresh_fitness_mean,
        "milestones": list(task.milestones),
        "fresh_mean_milestone_rates": [
            float(np.mean([s.fresh_milestone_rates[k] for s in scores])) for k in range(len(task.milestones))
        ],
    }
    atomic_write(out / "posteval.json", (dumps(result, indent=2) + "\n").encode())
    return result
