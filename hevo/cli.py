"""The `hevo` command line.  Bad input ends in one clear message and a non-zero status, never a traceback."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import click
from pydantic import ValidationError
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from hevo.config import ConfigError, NodeConfig, load_node

EXIT_BAD_INPUT = 2
console = Console(stderr=True)


def _fail(msg: str) -> None:
    console.print(f"[bold red]error:[/] {msg}", highlight=False, soft_wrap=True)
    sys.exit(EXIT_BAD_INPUT)


def _threads(n: int | None) -> None:
    if n is not None:
        import numba

        if not 1 <= n <= numba.config.NUMBA_NUM_THREADS:
            _fail(f"--threads must be between 1 and {numba.config.NUMBA_NUM_THREADS}")
        numba.set_num_threads(n)


@click.group()
@click.version_option(package_name="hevo")
def main() -> None:
    """Evolve hierarchical e-puck controllers (Duarte, Oliveira & Christensen 2015)."""


def _with_overrides(node: NodeConfig, path: str, **over: int | None) -> NodeConfig:
    ev = {k: v for k, v in over.items() if v is not None}
    if not ev:
        return node
    data = node.model_dump()
    data["evolution"].update(ev)
    try:
        return NodeConfig.model_validate(data)
    except ValidationError as exc:  # an out-of-range override
        raise ConfigError(f"{path}: command-line override rejected: {exc}") from None


@main.command()
@click.argument("config", type=click.Path(dir_okay=False))
@click.option("--runs", type=int, help="evolutionary runs (default from the config: 10)")
@click.option("--generations", type=int, help="generations per run")
@click.option("--population", type=int, help="genomes per generation")
@click.option("--samples", type=int, help="samples per genome and generation")
@click.option("--seed", type=int, help="master seed")
@click.option("--out", type=click.Path(file_okay=False), help="result directory (default runs/NODE)")
@click.option("--threads", type=int, help="compiled-kernel threads (default: all cores)")
def evolve(config, runs, generations, population, samples, seed, out, threads) -> None:
    """Evolve the node in CONFIG; re-running with the same --out resumes where it stopped."""
    from hevo.evolve import evolve_run, prepare_output

    try:
        node = _with_overrides(
            load_node(config), config, runs=runs, generations=generations, population=population,
            samples=samples, seed=seed,
        )  # fmt: skip
        _threads(threads)
        out_dir = Path(out) if out else Path("runs") / node.name
        prepare_output(node, out_dir)
        task = node.make_task()
    except ConfigError as exc:
        _fail(str(exc))
    ev = node.evolution
    console.print(
        f"[bold]{node.name}[/]: task {node.task}, {len(node.inputs)}-{node.hidden}-2 CTRNN, {ev.runs} runs x "
        f"{ev.generations} generations, {ev.population} genomes x {ev.samples} samples -> {out_dir}"
    )
    columns = (
        TextColumn("run {task.fields[run]}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("best {task.fields[best]:.3f} mean {task.fields[mean]:.3f}"),
        TextColumn("{task.fields[rate]:.2f} M steps/s"),
        TimeRemainingColumn(),
    )
    t_start = time.perf_counter()
    with Progress(*columns, console=console, transient=False) as bar:
        total = bar.add_task("evolve", total=ev.runs * ev.generations, run=0, best=0.0, mean=0.0, rate=0.0)
        for r in range(ev.runs):

            def report(run, gen, state, rate, r=r):
                bar.update(
                    total,
                    completed=r * ev.generations + gen,
                    run=run,
                    best=state.history["best"][-1],
                    mean=state.history["mean"][-1],
                    rate=rate / 1e6,
                )

            state = evolve_run(node, task, r, out_dir, progress=report)
            bar.update(total, completed=(r + 1) * ev.generations, run=r)
            if not console.is_terminal:
                console.print(f"run {r}: generation {state.generation}, best fitness {state.best_fitness:.4f}")
    console.print(f"done in {time.perf_counter() - t_start:.1f} s; next: hevo posteval {out_dir}")


@main.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--samples", type=int, help="samples per environment configuration (default from the config: 100)")
@click.option("--json", "as_json", is_flag=True, help="print the result as one JSON object")
@click.option("--threads", type=int, help="compiled-kernel threads (default: all cores)")
def posteval(directory, samples, as_json, threads) -> None:
    """Post-evaluate the best genome of every run in DIRECTORY (the --out of `hevo evolve`)."""
    from hevo.posteval import posteval as run_posteval

    if samples is not None and samples < 1:
        _fail("--samples must be at least 1")
    try:
        _threads(threads)
        result = run_posteval(Path(directory), samples)
    except ConfigError as exc:
        _fail(str(exc))
    if as_json:
        click.echo(json.dumps(result))
        return
    table = Table(title=f"{result['node']}: {result['samples_per_config']} samples x {result['configs']} configs")
    for col in ("run", "generation", "solve rate", "fitness mean ± sd"):
        table.add_column(col, justify="right")
    for s in result["runs"]:
        table.add_row(
            str(s["run"]), str(s["generation"]), f"{100 * s['solve_rate']:.1f} %",
            f"{s['fitness_mean']:.3f} ± {s['fitness_sd']:.3f}",
        )  # fmt: skip
    Console().print(table)
    click.echo(
        f"best run {result['best_run']}: {100 * result['best_solve_rate']:.1f} % solved; "
        f"mean over runs {100 * result['mean_solve_rate']:.1f} %"
    )


if __name__ == "__main__":
    main()
