"""The `hevo` command line.  Bad input ends in one clear message and a non-zero status, never a traceback."""

from __future__ import annotations

import json
import math
import signal
import sys
import time
from collections.abc import Iterable
from pathlib import Path

import click
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from hevo.config import ConfigError, NodeConfig, load_node, with_evolution
from hevo.exits import ExitCode
from hevo.files import dumps

console = Console(stderr=True)


def _name_column(table: Table, names: Iterable[str]) -> None:
    """The node column, never wrapped or cut: on a narrow terminal the other columns give way."""
    table.add_column("node", no_wrap=True, min_width=max(len(n) for n in names))


def _fail(msg: str) -> None:
    console.print(f"[bold red]error:[/] {escape(msg)}", highlight=False, soft_wrap=True)
    sys.exit(ExitCode.BAD_INPUT)


def _threads(n: int | None) -> None:
    if n is not None:
        import numba

        if not 1 <= n <= numba.config.NUMBA_NUM_THREADS:
            _fail(f"--threads must be between 1 and {numba.config.NUMBA_NUM_THREADS}")
        numba.set_num_threads(n)


class _Commands(click.Group):
    """Ctrl-C ends any command with 130, as the shell reports SIGINT, instead of click's "Aborted!" and 1 (which
    means DIFFERS here); a command with something to stop (hevo offboard's motors) stops it first itself.  An
    OSError no command foresaw is a clear error naming the file, not a traceback."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt:
            console.print("interrupted; an evolution resumes from its last checkpoint on the next hevo evolve")
            sys.exit(ExitCode.signalled(signal.SIGINT))
        except OSError as exc:  # the file system refused (name too long, permissions, a device gone): say which
            where = f"{exc.filename}: " if exc.filename else ""
            _fail(f"{where}{exc.strerror or exc}")


@click.group(cls=_Commands, context_settings={"show_default": True, "max_content_width": 100})
@click.version_option(package_name="hevo")
def main() -> None:
    """Evolve hierarchical e-puck controllers (Duarte, Oliveira & Christensen 2015)."""


def _progress_columns() -> tuple:
    return (
        TextColumn("{task.fields[node]} run {task.fields[run]}/{task.fields[runs]}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("generations"),
        TextColumn("best {task.fields[best]:.3f} mean {task.fields[mean]:.3f}"),
        TextColumn("{task.fields[rate]:.2f} M steps/s"),
        TimeRemainingColumn(),
    )


def _reporter(bar: Progress, node: NodeConfig):
    """A progress callback for `evolve_run` that drives one bar over all runs of `node`."""
    ev = node.evolution
    task = bar.add_task(node.name, total=ev.runs * ev.generations, node=node.name, run=1, runs=ev.runs, best=0.0,
                        mean=0.0, rate=0.0)  # fmt: skip

    def report(run, gen, state, rate):
        bar.update(
            task, completed=run * ev.generations + gen, run=run + 1, best=state.history["best"][-1],
            mean=state.history["mean"][-1], rate=rate / 1e6,
        )  # fmt: skip
        if not console.is_terminal and gen == ev.generations:
            console.print(f"{node.name} run {run}: best fitness {state.best_fitness:.4f}")

    return report


@main.command()
@click.argument("config", type=click.Path(dir_okay=False))
@click.option("--runs", type=int, help="evolutionary runs per node (default from the config: 10)")
@click.option("--generations", type=int, help="generations per run")
@click.option("--population", type=int, help="genomes per generation")
@click.option("--samples", type=int, help="samples per genome and generation")
@click.option("--seed", type=int, help="master seed")
@click.option("--out", type=click.Path(file_okay=False), help="node file: result directory (default runs/NODE)")
@click.option("--from", "start", metavar="NODE", help="tree file: re-evolve NODE and every node above it")
@click.option("--only", metavar="NODE", help="tree file: evolve NODE only (its children must be done)")
@click.option(
    "--results",
    type=click.Path(file_okay=False),
    help="tree file: selected results here [default: the tree's; with overrides, trained-OVERRIDES beside it]",
)
@click.option("--work", type=click.Path(file_okay=False), help="tree file: run directories here (default: the tree's)")
@click.option("--threads", type=int, help="compiled-kernel threads (default: all cores)")
@click.option("--cluster", metavar="SPEC", help="run on dask: local[:N], tcp://HOST:PORT or slurm (hevo[cluster])")
@click.option("--cluster-config", type=click.Path(dir_okay=False), help="YAML of SLURMCluster options, and jobs: N")
def evolve(
    config, runs, generations, population, samples, seed, out, start, only, results, work, threads, cluster,
    cluster_config,
) -> None:  # fmt: skip
    """Evolve a tree (TREE.yaml: every node bottom-up, cached) or a single node (NODE.yaml).

    Re-running resumes where it stopped; in a tree only missing or stale nodes are evolved.
    """
    from hevo.pipeline import Scale

    scale = Scale(results, runs, generations, population, samples, seed)
    try:
        _threads(threads)
        from hevo.tree import is_tree_file

        tree_file = is_tree_file(config)
        if tree_file and out:
            raise ConfigError("--out is for a node file; a tree names its directories (`results:`, `work:`)")
        if not tree_file and (start or only or results or work):
            raise ConfigError(f"{config}: --from, --only, --results and --work need a tree file (with `nodes:`)")
    except ConfigError as exc:
        _fail(str(exc))
    if cluster:
        _evolve_on_cluster(config, tree_file, scale, start, only, work, out, cluster, cluster_config)
    elif tree_file:
        _evolve_tree(config, scale, start, only, work)
    else:
        _evolve_node(config, scale, out)


def _evolve_on_cluster(config, tree_file, scale, start, only, work, out, spec, spec_config) -> None:
    from hevo.cluster import TreeRef, evolve_tree_distributed, make_client, node_run_task

    t_start = time.perf_counter()
    overrides = tuple(sorted(scale.overrides().items()))
    client = None
    try:
        client, threads = make_client(spec, spec_config)
        console.print(f"dask cluster {spec}: {len(client.scheduler_info()['workers'])} worker(s)")
        if tree_file:
            ref = TreeRef(str(Path(config).resolve()), overrides, scale.results, work)
            evolved = evolve_tree_distributed(
                client, ref, only, start, threads, announce=lambda n, m: console.print(f"[bold]{n}[/]: {m}")
            )
            console.print(f"{len(evolved)} node(s) evolved in {time.perf_counter() - t_start:.1f} s on {spec}")
        else:
            node = with_evolution(load_node(config), config, **scale.overrides())
            out_dir = Path(out) if out else Path("runs") / node.name
            from hevo.evolve import prepare_output

            prepare_output(node, out_dir)
            futs = [
                client.submit(
                    node_run_task,
                    str(Path(config).resolve()),
                    overrides,
                    str(out_dir.resolve()),
                    r,
                    threads,
                    pure=False,
                )  # fmt: skip
                for r in range(node.evolution.runs)
            ]
            gens = client.gather(futs)
            console.print(f"{len(gens)} run(s) done in {time.perf_counter() - t_start:.1f} s on {spec}; next: "
                          f"hevo posteval {out_dir}")  # fmt: skip
    except ConfigError as exc:
        _fail(str(exc))
    finally:
        if client is not None:
            cluster = client.cluster
            client.close()
            if cluster is not None:
                cluster.close()


def scale_options(f):
    """--results and the evolution overrides, the same on every command that reads a tree's results, handed to
    the command as one `scale` (pipeline.Scale): a tree evolved with overrides is found again by the same ones."""
    import functools

    from hevo.pipeline import Scale

    names = ("results", "runs", "generations", "population", "samples", "seed")

    @functools.wraps(f)
    def with_scale(**kw):
        return f(scale=Scale(**{k: kw.pop(k) for k in names}), **kw)

    opts = [
        click.option(
            "--results",
            type=click.Path(file_okay=False),
            help="tree file: selected results here [default: the tree's; with overrides, trained-OVERRIDES beside it]",
        ),  # fmt: skip
        click.option("--runs", type=int, help="override: evolutionary runs per node"),
        click.option("--generations", type=int, help="override: generations per run"),
        click.option("--population", type=int, help="override: genomes per generation"),
        click.option("--samples", type=int, help="override: samples per genome and generation"),
        click.option("--seed", type=int, help="override: master seed"),
    ]
    for opt in reversed(opts):
        with_scale = opt(with_scale)
    return with_scale


def _evolve_tree(config: str, scale, start: str | None, only: str | None, work: str | None) -> None:
    from hevo.pipeline import Resolver, evolve_tree, plan

    t_start = time.perf_counter()
    try:
        tree = scale.tree(config, work)
        if scale.results or scale.overrides():
            console.print(f"selected results in {tree.results_dir}", soft_wrap=True)  # a path stays one word
        if start is not None and only is not None:
            raise ConfigError("--only and --from: give one (--only evolves one node, --from a node and its ancestors)")
        if start is not None:  # say what --from will throw away before it does
            order, forced = plan(tree, None, start)
            again = [n for n in order if n in forced and hasattr(tree.nodes[n], "evolution")]
            console.print(f"--from {start}: re-evolving {', '.join(again)} from scratch (their run directories are "
                          "emptied), then what else is missing or stale")  # fmt: skip
        with Progress(*_progress_columns(), console=console, transient=False) as bar:

            def announce(name: str, msg: str) -> None:
                bar.console.print(f"[bold]{name}[/]: {msg}")

            evolved = evolve_tree(
                tree, only=only, start=start, announce=announce,
                progress_for=lambda name: _reporter(bar, tree.nodes[name]),
            )  # fmt: skip
        res = Resolver(tree)
        rows = [res.status(n) for n in tree.order()]
    except ConfigError as exc:
        _fail(str(exc))
    table = Table(title=f"{tree.name}: selected results in {tree.results_dir}")
    _name_column(table, tree.nodes)
    for col in ("kind", "best solved", "on fresh samples", "mean solved"):
        table.add_column(col)
    for r in rows:
        if r.best_solve_rate is not None:
            fresh = "" if r.fresh_solve_rate is None else f"{100 * r.fresh_solve_rate:.1f} %"
            table.add_row(r.name, r.kind, f"{100 * r.best_solve_rate:.1f} %", fresh, f"{100 * r.mean_solve_rate:.1f} %")
    Console().print(table)
    console.print(f"{len(evolved)} node(s) evolved in {time.perf_counter() - t_start:.1f} s")


def _evolve_node(config: str, scale, out: str | None) -> None:
    from hevo.evaluate import Subject
    from hevo.evolve import check_writable, evolve_run, load_run, prepare_output, run_lock

    try:
        node = with_evolution(load_node(config), config, **scale.overrides())
        out_dir = Path(out) if out else Path("runs") / node.name
        check_writable(out_dir, "checkpoints")
        prepare_output(node, out_dir)
        subject = Subject.primitive(node)
        ev = node.evolution
        states = [load_run(out_dir, r, ev.population, subject.genome_length) for r in range(ev.runs)]
    except ConfigError as exc:
        _fail(str(exc))
    net = (f"NEAT network of {len(node.inputs)} inputs, up to {node.hidden} hidden neurons and {ev.neat.max_links} "
           f"links, {node.n_outputs} outputs" if ev.algorithm == "neat" else
           f"{len(node.inputs)}-{node.hidden}-{node.n_outputs} CTRNN ({ev.algorithm})")  # fmt: skip
    console.print(
        f"[bold]{node.name}[/]: task {node.task}, {net}, {ev.runs} runs x "
        f"{ev.generations} generations, {ev.population} genomes x {ev.samples} samples -> {out_dir}"
    )
    t_start = time.perf_counter()
    if all(s is not None and s.generation >= ev.generations for s in states):
        console.print(f"every run has finished its {ev.generations} generations already; next: hevo posteval {out_dir}")
        return
    try:
        with run_lock(out_dir), Progress(*_progress_columns(), console=console, transient=False) as bar:
            report = _reporter(bar, node)
            for r in range(ev.runs):
                evolve_run(subject, r, out_dir, progress=report)
    except ConfigError as exc:
        _fail(str(exc))
    console.print(f"done in {time.perf_counter() - t_start:.1f} s; next: hevo posteval {out_dir}")


@main.command()
@click.argument("tree_file", metavar="TREE.yaml", type=click.Path(dir_okay=False))
@click.option("--target", default="epuck", help="what to generate for (epuck)")
@click.option("--robot", default="epuck1", help="epuck1 (dsPIC, 8 KB RAM) or epuck2 (STM32F407)")
@click.option("--out", type=click.Path(file_okay=False), help="output directory (default export/TREE)")
@click.option("--ram-budget", type=int, help="controller RAM budget in bytes (default 2048 on the e-puck1)")
@click.option("--no-cycles", is_flag=True, help="skip counting cycles per step under simavr")
@click.option("--verify", type=int, metavar="STEPS", help="check the C bit for bit on host, AVR and Cortex-M4")
@click.option("--json", "as_json", is_flag=True, help="print the footprint report as one JSON object")
@scale_options
def export(tree_file, target, robot, out, ram_budget, no_cycles, verify, as_json, scale) -> None:
    """Generate fixed-point C for a trained tree and measure its footprint with the cross compilers.

    Exits 3, and writes an off-board runner configuration instead, when the tree does not fit the RAM budget;
    exits 1 when --verify finds the C differing from the Python reference.
    """
    from hevo.export import Differs, export_tree

    def say(msg: str) -> None:
        console.print(msg, highlight=False)

    try:
        done = export_tree(tree_file, scale, target=target, robot=robot, out=out, ram_budget=ram_budget,
                           cycles=not no_cycles, steps=verify, say=say)  # fmt: skip
    except ConfigError as exc:
        _fail(str(exc))
    except Differs as exc:
        console.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False, soft_wrap=True)
        sys.exit(ExitCode.DIFFERS)
    report = done.report
    if as_json:
        click.echo(json.dumps(done.footprint))
    else:
        table = Table(title=f"{done.tree.name} on the {robot}: {done.out_dir}")
        for col in ("node", "flash (B)", "RAM (B)"):
            table.add_column(col)
        for n in report.nodes:
            table.add_row(n.node, str(n.flash_bytes), str(n.ram_bytes))
        Console().print(table)
        cyc = (
            ""
            if report.cycles_per_step is None
            else (f"; {report.cycles_per_step} cycles per step on the AVR, {report.step_ms_on_epuck1} ms at 14.7 MIPS")
        )
        click.echo(f"RAM {report.ram_bytes} B (data {report.data_bytes}, bss {report.bss_bytes}, stack "
                   f"{report.stack_bytes}) of {report.ram_budget}; flash {report.flash_bytes} B{cyc}")  # fmt: skip
    if done.offboard is not None:
        console.print(f"[bold red]does not fit:[/] {escape('; '.join(report.over))}; wrote {done.offboard} "
                      f"for the off-board runner (hevo offboard)")  # fmt: skip
        sys.exit(ExitCode.DOES_NOT_FIT)


@main.command("virtual-epuck")
@click.option("--env", "task", default="solve-maze", help="the task whose arena the robot is in")
@click.option("--seed", type=int, default=0, help="draws the arena, the start and the sensor noise")
@click.option("--config", type=int, default=0, help="the environment configuration (a light combination, ...)")
@click.option("--drop-after", type=int, help="fault: drop the link after N control cycles")
@click.option("--delay-ms", type=float, default=0.0, help="fault: delay every reply")
@click.option("--corrupt-every", type=int, help="fault: corrupt every K-th reply")
@click.option("--baud", type=int, default=115200, help="serial line timing of the replies (0: none)")
@click.option("--rules", type=click.Choice(["jbotevolver", "hevo-0.1"]), default="jbotevolver", show_default=True,
              help="the task's rules: match the tree's (docs/simulator.md)")  # fmt: skip
@click.option("--outcome", "outcome_file", type=click.Path(dir_okay=False),
              help="write the outcome here as JSON when the episode ends (hevo offboard --until-outcome)")  # fmt: skip
@click.option("--ir-table", type=click.Path(dir_okay=False),
              help="the IR table its sensors answer with (match the tree's sensors.ir_table)")  # fmt: skip
def virtual_epuck(task, seed, config, drop_after, delay_ms, corrupt_every, baud, rules, outcome_file, ir_table) -> None:
    """A virtual e-puck (pymunk) on a pseudo-terminal, answering the e-puck1 protocols (ASCII and binary) and the
    e-puck2's.

    Prints the terminal's path, serves until the runner disconnects, then prints the outcome as JSON.
    """
    from dataclasses import asdict

    from hevo.robot.virtual import Server, VirtualEpuck
    from hevo.sim.tables import TableError, load_ir_table
    from hevo.tasks import TASKS

    if task not in TASKS or not TASKS[task].in_pymunk:
        _fail(f"--env {task}: expected one of {', '.join(sorted(t for t in TASKS if TASKS[t].in_pymunk))}")
    if baud < 0:
        _fail(f"--baud {baud}: expected a baud rate, or 0 for no line timing")
    try:
        table = load_ir_table(ir_table) if ir_table else None
    except TableError as exc:
        _fail(str(exc))
    robot = VirtualEpuck.for_task(task, seed, config, rules, table)
    srv = Server(robot, "auto", drop_after, delay_ms, corrupt_every, baud, Path(outcome_file) if outcome_file else None)
    click.echo(srv.path, nl=True)
    sys.stdout.flush()
    try:
        out = srv.serve()
    except KeyboardInterrupt:
        out = srv.robot.out
    click.echo(json.dumps(asdict(out)))


@main.command("transfer-check")
@click.argument("tree_file", metavar="TREE.yaml", type=click.Path(dir_okay=False))
@click.option("--samples", type=int, default=10, help="samples per environment configuration")
@click.option("--json", "as_json", is_flag=True, help="print the solve rates as one JSON object")
@click.option("--results", type=click.Path(file_okay=False), help="selected results here [default: the tree's]")
def transfer_check_cmd(tree_file, samples, as_json, results) -> None:
    """Post-evaluate a trained tree in pymunk and in the batched simulator over the same samples."""
    from dataclasses import asdict

    from hevo.evaluate import Subject
    from hevo.pipeline import Resolver
    from hevo.robot.transfer import transfer_check

    if samples < 1:
        _fail("--samples must be at least 1")
    try:
        from hevo.pipeline import Scale

        tree = Scale(results).tree(tree_file)
        spec = tree.nodes[tree.root]
        if not hasattr(spec, "task"):
            raise ConfigError(f"{tree_file}: the root {tree.root!r} has no task to post-evaluate")
        subject = Subject(spec, spec.make_task(), Resolver(tree).program())
    except ConfigError as exc:
        _fail(str(exc))
    if not subject.task.in_pymunk:
        _fail(f"transfer-check: the pymunk world has no doors, buttons or dust; {spec.task!r} needs them")
    rows = transfer_check(subject, samples)
    if as_json:
        click.echo(json.dumps({"tree": tree.name, "task": spec.task, "rows": [asdict(r) for r in rows]}))
        return
    table = Table(title=f"{tree.name}: solve rate, batched simulator vs pymunk ({samples} samples per config)")
    later = subject.task.phases[1:]
    cols = ["config", "samples"] + [f"reached {q}\n{w}" for q in later for w in ("batched", "pymunk")]
    for col in [*cols, "solved\nbatched", "solved\npymunk"]:
        table.add_column(col, justify="right")
    for r in rows:
        reached = [f"{100 * v:.0f} %" for pair in zip(r.batched_reached, r.pymunk_reached, strict=True) for v in pair]
        table.add_row(str(r.config), str(r.samples), *reached, f"{100 * r.batched:.0f} %", f"{100 * r.pymunk:.0f} %")
    Console().print(table)


@main.command()
@click.option("--port", required=True, help="serial device or pyserial URL")
@click.option("--protocol", default="epuck1-binary", help="epuck1-ascii, epuck1-binary or epuck2")
@click.option("--sensors", default="0,2,5,7", help="IR sensors to calibrate (hevo uses 0, 2, 5, 7)")
@click.option("--robot", "robot_id", default="my-epuck", help="a name for the robot in the table")
@click.option("--out", "out_file", required=True, type=click.Path(dir_okay=False), help="the table (CSV) to write")
@click.option("--seconds", type=float, default=10.0, help="sampling time per distance (paper: 10 s)")
@click.option("--rate", type=float, default=10.0, help="samples per second (paper: 10 Hz)")
def calibrate(port, protocol, sensors, robot_id, out_file, seconds, rate) -> None:
    """Sample the IR sensors at 0-12 cm, as the paper did, into a table the simulator reads."""
    from hevo.robot.calibrate import calibrate as run_calibration
    from hevo.robot.protocol import PROTOCOLS, Link, ProtocolError

    if protocol not in PROTOCOLS:
        _fail(f"--protocol {protocol}: expected one of {', '.join(PROTOCOLS)}")
    try:
        ids = [int(v) for v in sensors.split(",")]
        if not ids or any(not 0 <= i <= 7 for i in ids):
            raise ValueError
    except ValueError:
        _fail(f"--sensors {sensors}: expected IR numbers 0-7, comma separated")
    for opt, v, most in (("--seconds", seconds, 3600.0), ("--rate", rate, 1000.0)):
        if not (math.isfinite(v) and 0 < v <= most):
            _fail(f"{opt} {v}: expected a positive number up to {most:g}")

    def confirm(d: float) -> None:
        click.prompt(f"obstacle at {d:g} cm in front of IR {sensors}; Enter when ready", default="",
                     show_default=False, err=True)  # fmt: skip

    try:
        link = Link(port, PROTOCOLS[protocol]())
        try:
            run_calibration(link, ids, robot_id, Path(out_file), confirm, seconds, rate)
        finally:
            link.close()
    except ProtocolError as exc:
        _fail(str(exc))
    except click.Abort:
        _fail("calibration interrupted; no table written")
    console.print(f"wrote {out_file}: evolve with it by `sensors: {{ir_table: {out_file}}}` (docs/sensor-tables.md)")


MAX_DURATION_S = 7 * 24 * 3600


def _offboard_config(path: str) -> dict:
    """The off-board runner configuration `hevo export` writes for a tree that does not fit on board."""
    try:
        cfg = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not an off-board configuration from hevo export ({exc})") from None
    if not isinstance(cfg, dict) or not isinstance(cfg.get("tree"), str):
        raise ConfigError(f"{path}: expected a JSON object with the key tree (the tree file), as hevo export writes")
    return cfg


@main.command()
@click.argument("tree_file", metavar="TREE.yaml|offboard.json", type=click.Path(dir_okay=False))
@click.option("--port", required=True, help="serial device or pyserial URL (/dev/rfcomm0, socket://host:port)")
@click.option("--protocol", help="epuck1-ascii, epuck1-binary or epuck2 [default: offboard.json's, else epuck1-binary]")
@click.option("--duration", type=float, default=60.0, show_default=True, help="seconds to run")
@click.option("--period", type=float, default=0.1, show_default=True, help="control period in seconds (as simulated)")
@click.option("--log", "log_file", type=click.Path(dir_okay=False), help="one JSON line per cycle (docs/offboard.md)")
@click.option("--near-key", is_flag=True, help="Enter toggles the near-robot input (no teammate sensor)")
@click.option("--baud", type=int, default=115200, show_default=True, help="serial line speed")
@click.option("--until-outcome", "until", type=click.Path(dir_okay=False),
              help="end when this file appears: the virtual e-puck's --outcome, written at episode end")  # fmt: skip
@scale_options
def offboard(tree_file, port, protocol, duration, period, log_file, near_key, baud, until, scale) -> None:
    """Drive an e-puck over its serial link with a trained tree, off board.

    The motors stop on every exit: the end of --duration, an error, a lost link, Ctrl-C, SIGTERM or SIGHUP.
    Exit status 0 for a clean run, 4 when the link failed (even if it came back), 128 + N when signal N
    stopped it.
    """
    from dataclasses import replace

    from hevo.export import robot_can_feed
    from hevo.pipeline import Resolver, robot_ir_table, robot_jbot_compat
    from hevo.robot.offboard import LinkLost, NearKey, Stopped, outcome_file, run
    from hevo.robot.protocol import PROTOCOLS, Link, ProtocolError

    if not (math.isfinite(duration) and 0 < duration <= MAX_DURATION_S):
        _fail(f"--duration {duration}: expected seconds in (0, {MAX_DURATION_S}]")
    if not (math.isfinite(period) and 0.001 <= period <= 10):
        _fail(f"--period {period}: expected a control period of 0.001 to 10 seconds")
    if baud < 1:
        _fail(f"--baud {baud}: expected a positive baud rate")
    try:
        if tree_file.endswith(".json"):  # what hevo export wrote: the tree, its results and overrides
            cfg = _offboard_config(tree_file)
            protocol = protocol or cfg.get("protocol")
            tree_file = cfg["tree"]
            given = cfg.get("overrides") if isinstance(cfg.get("overrides"), dict) else {}
            kept = {k: v for k, v in given.items() if k in scale.__dataclass_fields__ and getattr(scale, k) is None}
            scale = replace(scale, results=scale.results or cfg.get("results"), **kept)
        tree = scale.tree(tree_file)
        prog = Resolver(tree).program()
        robot_can_feed(prog, tree_file)
        table = robot_ir_table(tree)
        jbot = robot_jbot_compat(tree)
    except ConfigError as exc:
        _fail(str(exc))
    protocol = protocol or "epuck1-binary"
    if protocol not in PROTOCOLS:
        _fail(f"--protocol {protocol}: expected one of {', '.join(PROTOCOLS)}")

    def connect():
        return Link(port, PROTOCOLS[protocol](), baudrate=baud)

    try:
        summary = run(prog, connect, duration_s=duration, period_s=period, log=Path(log_file) if log_file else None,
                      near=NearKey() if near_key else (lambda: False), jbot_compat=jbot,
                      ended=outcome_file(Path(until)) if until else (lambda: None), ir_table=table)  # fmt: skip
    except (ProtocolError, OSError) as exc:
        _fail(str(exc))
    except LinkLost as exc:
        console.print(f"[bold red]error:[/] {escape(str(exc))}; motors stopped where the link allowed")
        sys.exit(ExitCode.LINK_LOST)
    except Stopped as exc:
        console.print(f"{exc}: motors stopped")
        sys.exit(ExitCode.signalled(exc.signum))
    end = f"; the episode ended: {summary.ended}" if summary.ended else ""
    console.print(
        f"{summary.cycles} cycles, {summary.overruns} overruns, {summary.reconnects} reconnects, p99 period jitter "
        f"{summary.period_ms_p99_jitter:.2f} ms; motors stopped{end}"
    )
    if summary.reconnects:
        console.print(f"[bold red]error:[/] the link failed and was reopened {summary.reconnects} times: the robot "
                      "stood still meanwhile, so this was not a clean run")  # fmt: skip
        sys.exit(ExitCode.LINK_LOST)


@main.command()
@click.argument("tree_file", metavar="TREE.yaml", type=click.Path(dir_okay=False))
@click.option("--node", help="the evolved node to watch [default: the root]")
@click.option("--task", help="run the node on this task instead of its own (with the rules it was evolved with)")
@click.option("--config", type=int, default=0, help="the environment configuration (a light combination, ...)")
@click.option("--sample", type=int, default=0, help="which sample of that configuration")
@click.option("--out", default="episode.html", type=click.Path(dir_okay=False), help="the page to write")
@scale_options
def watch(tree_file, node, task, config, sample, out, scale) -> None:
    """One episode of a trained tree as a self-contained HTML page: the arena, the robot and its path, its IR
    sensors, which primitive is active at each step; play, pause, scrub (docs/watch.md)."""
    import numpy as np

    from hevo.config import NodeConfig
    from hevo.controller.program import compile_program
    from hevo.evaluate import Subject
    from hevo.pipeline import Resolver, read_result
    from hevo.tasks import TASKS
    from hevo.watch import episode, write_page

    try:
        tree = scale.tree(tree_file)
        name = node or tree.root
        spec = tree.nodes.get(name)
        if not isinstance(spec, NodeConfig):
            evolved = [n for n, s in tree.nodes.items() if isinstance(s, NodeConfig)]
            raise ConfigError(f"--node {name}: expected an evolved node of {tree_file} ({', '.join(evolved)})")
        res = Resolver(tree)
        if res.status(name).state != "done":
            raise ConfigError(f"{tree_file}: {name} has no current result; run hevo evolve first")
        if task is not None:
            if task not in TASKS:
                raise ConfigError(f"--task {task}: expected one of {', '.join(sorted(TASKS))}")
            own = spec.make_task().opts
            spec = spec.model_copy(
                update={"task": task, "task_options": {"rules": own.rules, "end_on_collision": own.end_on_collision}}
            )
        subject = Subject(spec, spec.make_task(), compile_program(res.node(name, evolving=True)))
        if config not in subject.task.posteval_configs:
            raise ConfigError(f"--config {config}: {spec.task} has the configurations {subject.task.posteval_configs}")
        if sample < 0:
            raise ConfigError(f"--sample {sample}: expected 0 or more")
        genome = np.asarray(read_result(tree, name)["genome"], dtype=np.float64)
        data = episode(subject, genome, config, sample, spec.max_steps)
        write_page(data, Path(out))
    except ConfigError as exc:
        _fail(str(exc))
    except OSError as exc:
        _fail(f"cannot write {out}: {exc.strerror}")
    console.print(f"{data['title']}: {data['outcome']}; wrote {out}")


def _run_dir_curves(d: Path) -> tuple[str, dict, list[float]]:
    """A node's run directory: its name, the best fitness per generation of every run, the runs' solve rates."""
    from hevo.evolve import load_run
    from hevo.posteval import load_node_dir

    node = load_node_dir(d)
    runs = [s for s in (load_run(d, r) for r in range(node.evolution.runs)) if s is not None]
    rates = []
    if (d / "posteval.json").exists():
        try:
            rates = [float(x["solve_rate"]) for x in json.loads((d / "posteval.json").read_bytes())["runs"]]
        except (OSError, ValueError, KeyError, TypeError):
            raise ConfigError(f"{d / 'posteval.json'}: not a post-evaluation hevo wrote; remove it and run hevo "
                              f"posteval {d}") from None  # fmt: skip
    return node.name, {"best": [list(s.history["best"]) for s in runs if len(s.history["best"])]}, rates


@main.command("plot")
@click.argument("target", metavar="TREE.yaml|RUN_DIR", type=click.Path(exists=True))
@click.option("--out", default="fitness.png", type=click.Path(dir_okay=False),
              help="the fitness trajectories; the post-evaluation spread goes beside it (-spread.png)")  # fmt: skip
@scale_options
def plot_cmd(target, out, scale) -> None:
    """Fitness trajectories (best of each run per generation, their mean) and the post-evaluation spread of
    your own runs: every evolved node of a tree, or one node's run directory (hevo evolve NODE --out DIR)."""
    try:
        from hevo import plots
    except ImportError:
        _fail("hevo plot needs matplotlib: pip install 'hevo[plot]'")
    import numpy as np

    from hevo.config import NodeConfig
    from hevo.pipeline import Resolver, read_result

    curves: dict[str, dict] = {}
    spread: dict[str, list[float]] = {}
    try:
        if Path(target).is_dir():
            name, c, rates = _run_dir_curves(Path(target))
            curves[name], spread[name] = c, rates
        else:
            tree = scale.tree(target)
            res = Resolver(tree)
            for name in tree.order():
                if not isinstance(tree.nodes[name], NodeConfig) or res.key(name) is None:
                    continue
                if res.work_dir(name).exists():
                    _, curves[name], spread[name] = _run_dir_curves(res.work_dir(name))
                r = read_result(tree, name)
                if r is not None and r.get("key") == res.key(name):
                    spread[name] = [float(x["solve_rate"]) for x in r["posteval"]["runs"]]
                    curves.setdefault(name, {"best": r["history"]["best"]})
    except ConfigError as exc:
        _fail(str(exc))
    curves = {k: v for k, v in curves.items() if v["best"]}
    if not curves:
        _fail(f"{target}: no run has finished a generation yet; nothing to plot")
    outp = Path(out)
    try:
        outp.parent.mkdir(parents=True, exist_ok=True)
        plots.fitness_trajectories(curves, outp)
        wrote = [str(outp)]
        spread = {k: np.asarray(v) * 100 for k, v in spread.items() if v}
        if spread:
            side = outp.with_name(f"{outp.stem}-spread{outp.suffix or '.png'}")
            plots.boxplot(spread, side, "solve rate of each run (%)", "post-evaluation, every run")
            wrote.append(str(side))
    except OSError as exc:
        _fail(f"cannot write {exc.filename}: {exc.strerror}")
    console.print(f"{', '.join(curves)}: wrote {' and '.join(wrote)}")


@main.command()
@click.argument("log_file", metavar="LOG.jsonl", type=click.Path(dir_okay=False))
@click.argument("tree_file", metavar="[TREE.yaml]", required=False, type=click.Path(dir_okay=False))
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False), help="draw the run into this PNG")
@click.option("--html", "html_file", type=click.Path(dir_okay=False),
              help="the run as a self-contained page to play back in a browser (docs/watch.md)")  # fmt: skip
@click.option("--json", "as_json", is_flag=True, help="print the summary (and replay) as one JSON object")
def replay(log_file, tree_file, plot_file, html_file, as_json) -> None:
    """Summarise an off-board log; with TREE.yaml, re-step the tree on its inputs and check every cycle."""
    from dataclasses import asdict

    from hevo.robot.replay import load_log, plot, replay, summarise

    try:
        rows = load_log(Path(log_file))
        summary = summarise(rows)
        result = {"log": log_file, "summary": asdict(summary)}
        if tree_file:
            from hevo.pipeline import Resolver, robot_jbot_compat
            from hevo.tree import load_tree

            tree = load_tree(tree_file)
            prog = Resolver(tree).program()
            result["replay"] = asdict(replay(prog, rows, robot_jbot_compat(tree)))
        if plot_file:
            plot(rows, Path(plot_file), title=f"{log_file}: {summary.cycles} cycles")
        if html_file:
            from hevo.watch import log_data, write_page

            write_page(log_data(rows, f"{log_file}: {summary.cycles} cycles off board"), Path(html_file))
    except ConfigError as exc:
        _fail(str(exc))
    except OSError as exc:
        _fail(f"cannot write {exc.filename}: {exc.strerror}")
    if as_json:
        click.echo(json.dumps(result))
    else:
        console.print(
            f"{summary.cycles} cycles over {summary.seconds:.1f} s: mean period {summary.period_ms_mean:.1f} ms, "
            f"p99 jitter {summary.period_ms_p99_jitter:.2f} ms, {summary.overruns} overruns"
        )
        for path, share in summary.active_share.items():
            console.print(f"  {100 * share:5.1f} %  {escape(path)}")
        for written in (plot_file, html_file):
            if written:
                console.print(f"wrote {written}")
    if tree_file:
        rp = result["replay"]
        if not as_json:
            console.print(f"replayed with {escape(tree_file)}: {rp['matching']} of {rp['cycles']} cycles identical",
                          soft_wrap=True)  # fmt: skip
        if rp["first_mismatch"] is not None:
            m = rp["first_mismatch"]
            console.print(
                f"[bold red]differs[/] from cycle {m['cycle']}: logged {escape(m['logged']['active'])} "
                f"{m['logged']['speeds']}, replayed {escape(m['replayed']['active'])} {m['replayed']['speeds']}",
                soft_wrap=True,
            )
            sys.exit(ExitCode.DIFFERS)


@main.command()
@click.argument("tree_file", metavar="TREE.yaml", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="print the status as one JSON object")
@scale_options
def status(tree_file, as_json, scale) -> None:
    """Show each node of a tree: done / running / stale / missing, and its best solve rate."""
    from dataclasses import asdict

    from hevo.pipeline import Resolver

    try:
        tree = scale.tree(tree_file)
        res = Resolver(tree)
        rows = [res.status(n) for n in tree.order()]
    except ConfigError as exc:
        _fail(str(exc))
    if as_json:
        click.echo(json.dumps({"tree": tree.name, "root": tree.root, "nodes": [asdict(r) for r in rows]}))
        return
    table = Table(title=f"{tree.name}: {tree.results_dir}, children first", pad_edge=False)  # 2 columns more
    _name_column(table, tree.nodes)
    table.add_column("kind", no_wrap=True)
    table.add_column("state", no_wrap=True)
    table.add_column("detail")
    table.add_column("best", justify="right", no_wrap=True)
    fresh = any(r.fresh_solve_rate is not None for r in rows)  # results from hevo 0.2 on: the column fits then
    if fresh:
        table.add_column("fresh", justify="right", no_wrap=True)
    table.add_column("mean", justify="right", no_wrap=True)
    short = {"evolved-primitive": "primitive", "evolved-arbitrator": "arbitrator"}
    colour = {"done": "green", "running": "cyan", "stale": "yellow", "missing": "red"}

    def pct(v: float | None) -> str:
        return "" if v is None else f"{100 * v:.1f} %"

    for r in rows:
        table.add_row(
            r.name, short.get(r.kind, r.kind), f"[{colour[r.state]}]{r.state}[/]", r.detail, pct(r.best_solve_rate),
            *([pct(r.fresh_solve_rate)] if fresh else []), pct(r.mean_solve_rate),
        )  # fmt: skip
    Console().print(table)


@main.command()
@click.argument("target", metavar="DIRECTORY|TREE.yaml", type=click.Path())
@click.option("--node", help="tree file: the evolved node whose runs to score (finished or not)")
@click.option("--samples", type=int, help="samples per environment configuration (default from the config: 100)")
@click.option("--json", "as_json", is_flag=True, help="print the result as one JSON object")
@click.option("--threads", type=int, help="compiled-kernel threads (default: all cores)")
def posteval(target, node, samples, as_json, threads) -> None:
    """Post-evaluate the best genome of every run in DIRECTORY (the --out of `hevo evolve NODE.yaml`), or of a
    tree's node: its runs so far, while the tree evolves (OUT/posteval.json; selection writes it again)."""

    from hevo.posteval import posteval as run_posteval

    if samples is not None and samples < 1:
        _fail("--samples must be at least 1")
    if not Path(target).exists():
        _fail(f"{target}: no such result directory or tree file")
    is_dir = Path(target).is_dir()
    if not is_dir and node is None:
        _fail(f"{target}: a tree file needs --node NODE (or give a node's result directory)")
    if is_dir and node is not None:
        _fail(f"{target}: --node goes with a tree file, not a result directory")
    try:
        _threads(threads)
        if is_dir:
            result = run_posteval(Path(target), samples)
        else:
            from hevo.pipeline import Resolver, posteval_node
            from hevo.tree import load_tree

            result = posteval_node(Resolver(load_tree(target)), node, samples)
    except ConfigError as exc:
        _fail(str(exc))
    if as_json:
        click.echo(dumps(result))
        return
    milestones = result.get("milestones", [])
    table = Table(title=f"{result['node']}: {result['samples_per_config']} samples x {result['configs']} configs")
    for col in ("run", "generation", "solve rate", "fitness mean ± sd", "fresh samples", *milestones):
        table.add_column(col, justify="right")
    for s in result["runs"]:
        table.add_row(
            str(s["run"]), str(s["generation"]), f"{100 * s['solve_rate']:.1f} %",
            f"{s['fitness_mean']:.3f} ± {s['fitness_sd']:.3f}", f"{100 * s['fresh_solve_rate']:.1f} %",
            *(f"{100 * v:.1f} %" for v in s["fresh_milestone_rates"]),
        )  # fmt: skip
    Console().print(table)
    click.echo(
        f"best run {result['best_run']}: {100 * result['best_solve_rate']:.1f} % solved "
        f"({100 * result['fresh_best_solve_rate']:.1f} % on fresh samples); "
        f"mean over runs {100 * result['mean_solve_rate']:.1f} % ({100 * result['fresh_mean_solve_rate']:.1f} %)"
    )
    if milestones:  # the paper's figures for the monolithic network: means over runs, of each milestone
        parts = zip(milestones, result["fresh_mean_milestone_rates"], strict=True)
        click.echo("mean over runs on fresh samples: " + ", ".join(f"{m} {100 * v:.1f} %" for m, v in parts))


if __name__ == "__main__":
    main()
