"""Scale-out on dask.distributed: a tree's runs on a cluster, with results identical to the in-process ones.

The tree becomes a task graph.  Per evolved node:

    prepare  (after its children's `select`)  decides whether the node is cached; creates (or empties, for
             --from) its run directory
    run r    (after `prepare`, one per run)  `evolve_run` — resumes from the run's last checkpoint
    select   (after every `run`)             post-evaluation, selection, RESULTS/NODE.json

so a parent starts as soon as its own children are done.  Every task works on files in the shared result
and run directories and returns only small values, so a task restarted on another worker after its worker
died resumes from the last generation checkpointed; and since a run is a pure function of (config, seed), the
results are those of `hevo evolve` in-process, whatever the number of workers.

Executors (`--cluster`): absent = in-process; `local` or `local:N` = a `LocalCluster` of N worker processes on
this machine (the cores shared among them); `tcp://HOST:PORT` = an existing dask scheduler;
`slurm` = a dask-jobqueue `SLURMCluster` (options from `--cluster-config FILE`).  Install with
`pip install hevo[cluster]`.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hevo.config import ConfigError, NodeConfig, read_yaml
from hevo.pipeline import Resolver, Scale, plan, prepare_node, select_node
from hevo.tree import PreprogrammedConfig, ReferenceConfig, Tree


@dataclass(frozen=True)
class TreeRef:
    """What a worker needs to rebuild the same tree: its file, the overrides and the directories."""

    path: str
    overrides: tuple[tuple[str, int], ...] = ()
    results: str | None = None
    work: str | None = None

    def load(self) -> Tree:
        return Scale(self.results, **dict(self.overrides)).tree(self.path, self.work)


def _threads(n: int | None) -> None:
    if n:
        import numba

        numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))


def prepare_task(ref: TreeRef, name: str, forced: bool, fresh: bool, threads: int | None, *_children: Any) -> bool:
    """True when the node must be evolved (not cached, or forced); its run directory is then ready."""
    res = Resolver(ref.load())
    if not forced and res.result_hash(name) is not None:
        return False
    prepare_node(res, name, fresh)
    return True


def run_task(ref: TreeRef, name: str, run: int, needed: bool, threads: int | None) -> int:
    """Evolve (or resume) one run; returns its finished generations."""
    if not needed:
        return 0
    from hevo.evolve import evolve_run

    _threads(threads)
    res = Resolver(ref.load())
    return evolve_run(res.subject(name), run, res.work_dir(name)).generation


def select_task(ref: TreeRef, name: str, needed: bool, threads: int | None, *_runs: int) -> str:
    """Post-evaluate and select; returns the node's result hash (what its parents' keys depend on)."""
    _threads(threads)
    res = Resolver(ref.load())
    if needed:
        select_node(res, name)
    h = res.result_hash(name)
    assert h is not None
    return h


def make_client(spec: str, config: str | None = None):
    """A dask Client for `--cluster SPEC`; returns (client, threads per task or None)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError("--cluster needs dask.distributed: pip install 'hevo[cluster]'") from None
    if spec == "local" or spec.startswith("local:"):
        try:
            n = int(spec.split(":", 1)[1]) if ":" in spec else (os.cpu_count() or 1)
        except ValueError:
            raise ConfigError(f"--cluster {spec}: expected local or local:N with N a number of workers") from None
        if n < 1:
            raise ConfigError(f"--cluster {spec}: at least one worker")
        threads = max(1, (os.cpu_count() or 1) // n)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster), threads
    if spec.startswith("tcp://"):
        try:
            return Client(spec, timeout="10s"), None
        except OSError as exc:
            raise ConfigError(f"--cluster {spec}: cannot reach the scheduler ({exc})") from None
    if spec == "slurm":
        try:
            from dask_jobqueue import SLURMCluster
        except ImportError:
            raise ConfigError("--cluster slurm needs dask-jobqueue: pip install 'hevo[cluster]'") from None
        opts: dict[str, Any] = {"cores": 1, "memory": "2GB", "processes": 1}
        jobs = 1
        if config:
            data, _ = read_yaml(config)
            if not isinstance(data, dict):
                raise ConfigError(f"{config}: expected a mapping of SLURMCluster options (queue, cores, ...)")
            data = dict(data)
            jobs = int(data.pop("jobs", 1))
            opts.update(data)
        try:
            cluster = SLURMCluster(**opts)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{config or '--cluster slurm'}: bad SLURMCluster options ({exc})") from None
        cluster.scale(jobs=jobs)
        return Client(cluster), None
    raise ConfigError(f"--cluster {spec}: expected local, local:N, tcp://HOST:PORT or slurm")


def evolve_tree_distributed(
    client,
    ref: TreeRef,
    only: str | None = None,
    start: str | None = None,
    threads: int | None = None,
    announce: Callable[[str, str], None] | None = None,
) -> list[str]:
    """The tree as a task graph on `client`; returns the nodes that were evolved (as `evolve_tree` does).

    A task whose worker dies is rescheduled by dask on another worker (up to the scheduler's
    `allowed-failures`, 3 by default) and resumes from the run's checkpoint.
    """
    from distributed import as_completed

    token = uuid.uuid4().hex[:8]  # task keys unique to this call
    tree = ref.load()
    res = Resolver(tree)
    order, forced = plan(tree, only, start)
    selected: dict[str, Any] = {}
    prepared: dict[str, Any] = {}
    for name in order:
        spec = tree.nodes[name]
        if isinstance(spec, PreprogrammedConfig):
            continue
        if isinstance(spec, ReferenceConfig):
            res.node(name)  # a clear error now when the referenced result is missing
            continue
        assert isinstance(spec, NodeConfig)
        kids = [selected[c] for c in spec.depends if c in selected]
        if only is not None:
            waiting = res.waiting(name)
            if waiting:
                raise ConfigError(f"{name}: {', '.join(waiting)} (which it needs) have no current result")
        fresh = name in forced and start is not None
        prep = client.submit(prepare_task, ref, name, name in forced, fresh, threads, *kids,
                             key=f"prepare-{tree.name}-{name}-{token}", pure=False)  # fmt: skip
        runs = [
            client.submit(
                run_task, ref, name, r, prep, threads, key=f"run-{tree.name}-{name}-{r:02d}-{token}", pure=False
            )
            for r in range(spec.evolution.runs)
        ]
        selected[name] = client.submit(select_task, ref, name, prep, threads, *runs,
                                       key=f"select-{tree.name}-{name}-{token}", pure=False)  # fmt: skip
        prepared[name] = prep
    names = {f.key: n for n, f in selected.items()}
    for fut in as_completed(list(selected.values())):
        fut.result()  # re-raises a task's error here
        if announce:
            announce(names[fut.key], "done")
    needed = client.gather(prepared)
    return [n for n in order if needed.get(n)]


def node_run_task(path: str, overrides: tuple, out: str, run: int, threads: int | None) -> int:
    """One run of a stand-alone node file (`hevo evolve NODE.yaml --cluster ...`)."""
    from hevo.config import load_node
    from hevo.evaluate import Subject
    from hevo.evolve import evolve_run

    _threads(threads)
    node = load_node(path)
    data = node.model_dump()
    data["evolution"].update(dict(overrides))
    return evolve_run(Subject.primitive(NodeConfig.model_validate(data)), run, Path(out)).generation
