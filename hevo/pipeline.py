"""Algorithm 1 over a tree file: children before parents, runs, post-evaluation, selection, and a cache.

Each evolved node's selected result is one small JSON file, `RESULTS/NODE.json` (docs/results.md), holding the
genome of the best run's best genome, the post-evaluation of every run and the fitness trajectories.  It is
keyed by a hash of the node's configuration *and its children's results*, so changing a node (or re-evolving a
child into something new) makes exactly that node and its ancestors stale, and `hevo evolve` recomputes only
those.  Run directories (checkpoints, resumable after a kill) live under `WORK/NODE/SHAPE/`, where SHAPE hashes
what shapes a generation (not how many there are), so raising `generations` extends the runs instead of
restarting them.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from hevo import __version__
from hevo.config import ConfigError, NodeConfig, with_evolution
from hevo.controller.program import (
    KIND_ARBITRATOR,
    KIND_PRIMITIVE,
    NET_CTRNN,
    NET_NEAT,
    Node,
    Program,
    compile_program,
)
from hevo.evaluate import Subject
from hevo.evolve import (
    Progress,
    check_writable,
    evolve_run,
    load_run,
    prepare_output,
    run_lock,
)
from hevo.files import atomic_write, dumps, pid_alive
from hevo.posteval import posteval_subject
from hevo.sim.tables import IRTable, default_ir_table
from hevo.tree import PreprogrammedConfig, ReferenceConfig, Tree, load_tree

DONE, RUNNING, STALE, MISSING = "done", "running", "stale", "missing"


def content_hash(obj: object) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:16]


def result_path(tree: Tree, name: str) -> Path:
    return tree.results_dir / f"{name}.json"


# the fields every reader of a result needs (docs/results.md)
PACE_GENERATIONS = 20  # the last generations of each run whose pace `hevo status` extrapolates
RESULT_KEYS = ("genome", "layout", "key", "hash", "run", "generation", "best_solve_rate", "mean_solve_rate", "posteval")


def read_result(tree: Tree, name: str) -> dict | None:
    p = result_path(tree, name)
    if not p.exists():
        return None
    try:
        r = json.loads(p.read_text(encoding="utf-8"))
        missing = [k for k in RESULT_KEYS if k not in r]
        if missing:
            raise ConfigError(f"{p}: a node result without {', '.join(missing)}; delete it to re-evolve {name!r}")
        genome, layout = r["genome"], r["layout"]
        g = np.asarray(genome, dtype=np.float64)
        for k in ("best_solve_rate", "mean_solve_rate"):
            if not 0.0 <= float(r[k]) <= 1.0:
                raise ValueError(k)
        int(r["run"]), int(r["generation"])
    except (OSError, ValueError, KeyError, TypeError):
        raise ConfigError(f"{p}: not a hevo node result; delete it to re-evolve {name!r}") from None
    # trusted only as written: the hash is of the genome it stores, every gene a finite number in range
    if g.ndim != 1 or not np.all(np.isfinite(g)) or np.abs(g).max(initial=0.0) > 1e6:
        raise ConfigError(f"{p}: its genome is not a list of finite genes; delete it to re-evolve {name!r}")
    if r["hash"] != content_hash([layout, genome]):
        raise ConfigError(f"{p}: its genome does not match its hash (edited or corrupted); delete it to re-evolve "
                          f"{name!r}")  # fmt: skip
    return r


@dataclass
class NodeStatus:
    name: str
    kind: str
    state: str
    detail: str
    best_solve_rate: float | None  # the selected run, on the samples it was selected on
    mean_solve_rate: float | None
    fresh_solve_rate: float | None = None  # the selected run on fresh samples (results from hevo >= 0.2)


class Resolver:
    """Keys, results and programs of one tree's nodes."""

    def __init__(self, tree: Tree):
        self.tree = tree
        self._others: dict[Path, Resolver] = {}

    def _other(self, name: str) -> tuple[Resolver, str]:
        other, target = self.tree.references[name]
        res = self._others.setdefault(other.path.resolve(), Resolver(other))
        return res, target

    def _run_score(self, name: str) -> dict:
        """The post-evaluation entry of the run a reference names (its target must have a current result)."""
        spec = self.tree.nodes[name]
        assert isinstance(spec, ReferenceConfig) and spec.run is not None
        res, target = self._other(name)
        runs = {int(x["run"]): x for x in read_result(res.tree, target)["posteval"].get("runs", [])}
        path = result_path(res.tree, target)
        if spec.run not in runs or "genome" not in runs[spec.run]:
            raise ConfigError(
                f"{self.tree.path}: node {name!r} reuses run {spec.run} of {target!r}, but {path} does not keep that "
                f"run's genome (results written before hevo kept every run's); delete it and run `hevo evolve "
                f"{res.tree.path} --only {target}` (with the node's run directories kept, that only selects again)"
            )
        return runs[spec.run]

    def _run_genome(self, name: str) -> np.ndarray:
        g = np.asarray(self._run_score(name)["genome"], dtype=np.float64)
        if g.ndim != 1 or not np.all(np.isfinite(g)):
            res, target = self._other(name)
            raise ConfigError(f"{result_path(res.tree, target)}: run {self._run_score(name)['run']}'s genome is not "
                              f"a list of finite genes")  # fmt: skip
        return g

    # ---- keys
    def waiting(self, name: str) -> list[str]:
        """The children and start_from node of `name` that have no current result yet."""
        return [c for c in self.tree.depends(name) if self.result_hash(c) is None]

    def result_hash(self, name: str) -> str | None:
        """What a parent's key depends on: the hash of this node's current result (None: not available)."""
        spec = self.tree.nodes[name]
        if isinstance(spec, PreprogrammedConfig):
            node = spec.make().node(name)
            what = ["preprogrammed", spec.behaviour, node.params.tolist()]
            # JBotEvolver's behaviours set the wheels themselves (hevo.controller.program.Node.direct): the nodes
            # above one evolved before that was modelled are stale
            return content_hash(what + (["sets the wheels"] if node.direct else []))
        if isinstance(spec, ReferenceConfig):
            res, target = self._other(name)
            if spec.run is None or res.result_hash(target) is None:
                return res.result_hash(target)
            return content_hash([read_result(res.tree, target)["layout"], self._run_genome(name).tolist()])
        r = read_result(self.tree, name)
        key = self.key(name)
        return r["hash"] if r is not None and key is not None and r["key"] == key else None

    def shape_digest(self, name: str) -> str | None:
        spec = self.tree.nodes[name]
        assert isinstance(spec, NodeConfig)
        kids = [self.result_hash(c) for c in spec.depends]
        if any(k is None for k in kids):
            return None
        return content_hash([spec.digest(), kids])

    def key(self, name: str) -> str | None:
        spec = self.tree.nodes[name]
        assert isinstance(spec, NodeConfig)
        shape = self.shape_digest(name)
        if shape is None:
            return None
        ev = spec.evolution
        return content_hash([shape, ev.generations, ev.runs, spec.posteval.samples])

    def work_dir(self, name: str) -> Path:
        shape = self.shape_digest(name)
        assert shape is not None
        return self.tree.work_dir / name / shape

    # ---- programs
    def node(self, name: str, evolving: bool = False) -> Node:
        """The program node of `name` and its subtree, trained results filled in."""
        spec = self.tree.nodes[name]
        if isinstance(spec, PreprogrammedConfig):
            return spec.make().node(name)
        if isinstance(spec, ReferenceConfig):
            res, target = self._other(name)
            if res.result_hash(target) is None:
                raise ConfigError(
                    f"{self.tree.path}: node {name!r} refers to {target!r} of {res.tree.path}, which has no current "
                    f"result; run `hevo evolve {res.tree.path}` first"
                )
            n = res.node(target)
            n.name = name
            if spec.run is not None:
                g = self._run_genome(name)
                if len(g) != n.param_length():
                    raise ConfigError(f"{result_path(res.tree, target)}: run {spec.run}'s genome has {len(g)} genes, "
                                      f"the node needs {n.param_length()}")  # fmt: skip
                n.params = g
            return n
        kids = [self.node(c) for c in spec.children]
        params = None
        if not evolving:
            r = read_result(self.tree, name)
            if r is None or self.key(name) is None or r["key"] != self.key(name):
                raise ConfigError(f"{self.tree.path}: node {name!r} has no current result; run `hevo evolve` first")
            params = np.array(r["genome"], dtype=np.float64)
        kind = KIND_ARBITRATOR if spec.kind == "evolved-arbitrator" else KIND_PRIMITIVE
        neat = spec.evolution.algorithm == "neat"
        node = Node(
            name, kind, spec.input_ids, spec.hidden, children=kids, params=params, n_out=len(spec.outputs),
            keep_outputs=kind == KIND_ARBITRATOR and not spec.reset_outputs,
            network=NET_NEAT if neat else NET_CTRNN, max_links=spec.evolution.neat.max_links if neat else 0,
        )  # fmt: skip
        if params is not None and len(params) != node.param_length():
            net = "NEAT network's encoding" if neat else "CTRNN"
            raise ConfigError(
                f"{result_path(self.tree, name)}: genome of {len(params)} genes, but the node's "
                f"{len(spec.inputs)}-{spec.hidden}-{spec.n_outputs} {net} needs {node.param_length()}"
            )
        return node

    def program(self, name: str | None = None) -> Program:
        """The trained controller rooted at `name` (default: the tree's root)."""
        return compile_program(self.node(name or self.tree.root))

    def subject(self, name: str) -> Subject:
        spec = self.tree.nodes[name]
        assert isinstance(spec, NodeConfig)
        start = None
        if spec.start_from is not None:
            if self.result_hash(spec.start_from) is None:  # no result, or one for another configuration
                raise ConfigError(f"{self.tree.path}: node {name!r} starts from {spec.start_from!r}, which has no "
                                  f"current result; evolve it first")  # fmt: skip
            start = np.array(read_result(self.tree, spec.start_from)["genome"], dtype=np.float64)
        return Subject(spec, spec.make_task(), compile_program(self.node(name, evolving=True)), start)

    # ---- status
    def status(self, name: str) -> NodeStatus:
        spec = self.tree.nodes[name]
        if isinstance(spec, PreprogrammedConfig):
            return NodeStatus(name, "preprogrammed", DONE, spec.behaviour, None, None)
        if isinstance(spec, ReferenceConfig):
            res, target = self._other(name)
            st = res.status(target)
            if spec.run is None or st.state != DONE:
                detail = f"{target} of {spec.tree}"
                return NodeStatus(
                    name, "reference", st.state, detail, st.best_solve_rate, st.mean_solve_rate, st.fresh_solve_rate
                )
            score = self._run_score(name)
            return NodeStatus(name, "reference", st.state, f"{target} run {spec.run} of {spec.tree}",
                              score["solve_rate"], st.mean_solve_rate, score.get("fresh_solve_rate"))  # fmt: skip
        r = read_result(self.tree, name)
        key = self.key(name)
        if r is not None and key is not None and r["key"] == key:
            return NodeStatus(name, spec.kind, DONE, f"run {r['run']}",
                              r["best_solve_rate"], r["mean_solve_rate"], r.get("fresh_solve_rate"))  # fmt: skip
        best = r["best_solve_rate"] if r else None
        mean = r["mean_solve_rate"] if r else None
        if key is None:
            waiting = [c for c in spec.depends if self.result_hash(c) is None]
            state = STALE if r else MISSING
            return NodeStatus(name, spec.kind, state, f"waits for {', '.join(waiting)}", best, mean)
        out = self.work_dir(name)
        lock = out / ".lock"
        if lock.exists():
            try:
                if pid_alive(int(lock.read_text().strip())):
                    return NodeStatus(name, spec.kind, RUNNING, _progress_text(spec, out), best, mean)
            except ValueError:
                pass
        detail = _progress_text(spec, out) if out.exists() else "not started"
        return NodeStatus(name, spec.kind, STALE if r else MISSING, detail, best, mean)


def _progress_text(spec: NodeConfig, out: Path) -> str:
    """ "g/G generations", and while some are done, the time the rest would take at the pace of the last ones
    (the median of each run's last PACE_GENERATIONS: the pace of the machine and thread count it ran with)."""
    ev = spec.evolution
    done = [s for s in (load_run(out, r) for r in range(ev.runs)) if s is not None]
    gens = sum(min(s.generation, ev.generations) for s in done)
    total = ev.runs * ev.generations
    text = f"{gens}/{total} generations"
    recent = [t for s in done for t in s.history["seconds"][-PACE_GENERATIONS:]]
    if recent and gens < total:
        text += f", {human_duration((total - gens) * float(np.median(recent)))} left"
    return text


def human_duration(seconds: float) -> str:
    """About how long: minutes below two hours, then hours."""
    minutes = seconds / 60
    return f"~{max(1, round(minutes))} min" if minutes < 120 else f"~{minutes / 60:.1f} h"


def robot_ir_table(tree: Tree) -> IRTable:
    """The IR table the whole tree was evolved with (its evolved nodes' `sensors.ir_table`, referenced trees'
    included): the robot's controller converts its readings through it, so the nodes must agree."""
    used: dict[str | None, list[str]] = {}
    trees = [tree, *(other for other, _ in tree.references.values())]
    for t in trees:
        for name, spec in t.nodes.items():
            if isinstance(spec, NodeConfig):
                path = spec.sensors.ir_table
                key = None if path is None else hashlib.sha256(Path(path).read_bytes()).hexdigest()
                used.setdefault(key, []).append(f"{name} ({path or 'the shipped table'})")
    if len(used) > 1:
        raise ConfigError(
            f"{tree.path}: the nodes were evolved with different IR tables (sensors.ir_table): "
            + "; ".join(", ".join(v) for v in used.values())
            + ". They run on one robot, whose readings are converted through one table: give them the same one"
        )
    for t in trees:
        for spec in t.nodes.values():
            if isinstance(spec, NodeConfig):
                return spec.ir_table()
    return default_ir_table()


def robot_jbot_compat(tree: Tree) -> bool:
    """Whether the tree's CTRNNs accumulate their outputs as JBotEvolver does (docs/controller.md): one setting
    for the whole tree, referenced trees included, since the robot's controller (C or off board) has one."""
    used = {
        spec.ctrnn.jbot_compat
        for t in (tree, *(other for other, _ in tree.references.values()))
        for spec in t.nodes.values()
        if isinstance(spec, NodeConfig)
    }
    if len(used) > 1:
        raise ConfigError(f"{tree.path}: nodes disagree on ctrnn.jbot_compat; the robot's controller has one setting")
    return next(iter(used), True)


@dataclass(frozen=True)
class Scale:
    """Which results of a tree a command means: `--results`, and the evolution overrides a reduced run was
    evolved with (a tree evolved with overrides is found again by the same overrides)."""

    results: str | None = None
    runs: int | None = None
    generations: int | None = None
    population: int | None = None
    samples: int | None = None
    seed: int | None = None

    def overrides(self) -> dict[str, int]:
        return {f.name: v for f in fields(self) if f.name != "results" and (v := getattr(self, f.name)) is not None}

    def tree(self, tree_file: str | Path, work: str | Path | None = None) -> Tree:
        """The tree with the overrides applied and its results directory: --results, else the overrides' own
        (overridden_results), else the tree's."""
        over = self.overrides()
        tree = with_overrides(load_tree(tree_file), **over)
        where = Path(self.results) if self.results else overridden_results(tree, **over)
        if where is not None:
            tree = replace(tree, results_dir=where)
        if work:
            tree = replace(tree, work_dir=Path(work))
        return tree


def with_overrides(tree: Tree, **over: int | None) -> Tree:
    """Every evolved node with `evolution` settings overridden (a named reduced scale, tests, demos)."""
    ev = {k: v for k, v in over.items() if v is not None}
    if not ev:
        return tree
    nodes = {}
    for name, spec in tree.nodes.items():
        if isinstance(spec, NodeConfig):
            spec = with_evolution(spec, f"{tree.path}: node {name!r}", **ev)
        nodes[name] = spec
    return Tree(tree.path, tree.name, tree.root, nodes, tree.results_dir, tree.work_dir, tree.references)


def overridden_results(tree: Tree, **over: int | None) -> Path | None:
    """Where a run with these overrides keeps its selected results when no --results is given: a directory of
    its own beside the tree's, named by the overrides, so that a small run never replaces the shipped results.
    None when there are no overrides."""
    ev = sorted((k, v) for k, v in over.items() if v is not None)
    if not ev:
        return None
    return tree.results_dir.parent / ("trained-" + "-".join(f"{k}{v}" for k, v in ev))


Announce = Callable[[str, str], None]  # node, message


def prepare_node(res: Resolver, name: str, fresh: bool = False) -> Path:
    """The node's run directory, created (or checked to hold this same configuration); emptied when `fresh`."""
    spec = res.tree.nodes[name]
    assert isinstance(spec, NodeConfig)
    out = res.work_dir(name)
    if fresh and out.exists():
        shutil.rmtree(out)
    extra = {"tree": str(res.tree.path), "children": {c: res.result_hash(c) for c in spec.children}}
    if spec.start_from is not None:
        extra["start_from"] = {spec.start_from: res.result_hash(spec.start_from)}
    prepare_output(spec, out, digest=res.shape_digest(name), extra=extra)
    return out


def select_node(res: Resolver, name: str) -> dict:
    """Post-evaluate every finished run of the node, pick the best and write RESULTS/NODE.json."""
    tree = res.tree
    spec = tree.nodes[name]
    assert isinstance(spec, NodeConfig)
    subject = res.subject(name)
    out = res.work_dir(name)
    ev = spec.evolution
    states = [load_run(out, r, ev.population, subject.genome_length) for r in range(ev.runs)]
    if any(s is None or s.generation < spec.evolution.generations for s in states):
        raise ConfigError(f"{out}: not every run of {name!r} has finished; evolve it first")
    # the node's own runs only: a tree whose `runs` was lowered keeps its further runs' directories
    pe = posteval_subject(subject, out, runs=list(range(spec.evolution.runs)))
    best = pe["best_run"]
    genome = states[best].best_genome
    layout = [len(spec.inputs), spec.hidden, spec.n_outputs]
    result = {
        "hevo": __version__,
        "tree": tree.name,
        "node": name,
        "kind": spec.kind,
        "task": spec.task,
        "key": res.key(name),
        "hash": content_hash([layout, genome.tolist()]),
        "inputs": spec.inputs,
        "children": spec.children,
        "layout": layout,
        "genome": genome.tolist(),
        "run": best,
        "generation": states[best].generation,
        "best_solve_rate": pe["best_solve_rate"],
        "mean_solve_rate": pe["mean_solve_rate"],
        "fresh_solve_rate": pe["fresh_best_solve_rate"],
        "posteval": pe,
        "evolution_seconds": round(float(sum(s.history["seconds"].sum() for s in states)), 1),
        "history": {k: [np.round(s.history[k], 6).tolist() for s in states] for k in ("best", "mean")},
    }
    tree.results_dir.mkdir(parents=True, exist_ok=True)
    atomic_write(result_path(tree, name), (dumps(result, indent=1) + "\n").encode())
    return result


def posteval_node(res: Resolver, name: str, samples: int | None = None) -> dict:
    """Post-evaluate the runs of a tree's node so far (finished or not: each run's best genome of its last
    generation), as selection will once every run is done; nothing is selected."""
    spec = res.tree.nodes.get(name)
    if not isinstance(spec, NodeConfig):
        evolved = [n for n, s in res.tree.nodes.items() if isinstance(s, NodeConfig)]
        raise ConfigError(f"{res.tree.path}: no evolved node {name!r} (evolved nodes: {', '.join(evolved)})")
    waiting = res.waiting(name)
    if waiting:
        raise ConfigError(f"{res.tree.path}: {name!r} waits for {', '.join(waiting)}; it has no runs to score yet")
    out = res.work_dir(name)
    runs = [r for r in range(spec.evolution.runs) if (out / f"run-{r:02d}" / "checkpoint.npz").exists()]
    if not runs:
        raise ConfigError(f"{out}: no run of {name!r} has finished a generation yet; run `hevo evolve` first")
    return posteval_subject(res.subject(name), out, samples, runs=runs)


def evolve_node(res: Resolver, name: str, progress: Progress | None = None, fresh: bool = False) -> dict:
    """All runs of one node (resumed where they stopped), their post-evaluation, and the selected result."""
    spec = res.tree.nodes[name]
    assert isinstance(spec, NodeConfig)
    check_writable(res.tree.results_dir, "the node's selected result")
    check_writable(res.work_dir(name), "checkpoints")
    out = prepare_node(res, name, fresh)
    subject = res.subject(name)
    with run_lock(out):
        for r in range(spec.evolution.runs):
            evolve_run(subject, r, out, progress)
        return select_node(res, name)


def plan(tree: Tree, only: str | None = None, start: str | None = None) -> tuple[list[str], set[str]]:
    """Which nodes to visit, children first, and which of them to re-evolve regardless of the cache."""
    for opt, v in (("--only", only), ("--from", start)):
        if v is not None and v not in tree.nodes:
            raise ConfigError(f"{opt} {v}: {tree.path} has no such node (it has {', '.join(tree.nodes)})")
    if only is not None:
        return [only], set()
    forced = {start} | tree.ancestors(start) if start is not None else set()
    return tree.order(), forced


def evolve_tree(
    tree: Tree,
    only: str | None = None,
    start: str | None = None,
    announce: Announce | None = None,
    progress_for: Callable[[str], Progress | None] | None = None,
) -> list[str]:
    """Algorithm 1: evolve what is missing or stale (and what `start`/`only` force); return the nodes evolved."""
    res = Resolver(tree)
    order, forced = plan(tree, only, start)
    evolved = []
    for name in order:
        spec = tree.nodes[name]
        if isinstance(spec, PreprogrammedConfig):
            continue
        if isinstance(spec, ReferenceConfig):
            res.node(name)  # raises a clear error when the referenced result is missing
            continue
        waiting = res.waiting(name)
        if waiting:
            needs = ", ".join(waiting)
            raise ConfigError(f"{name}: {needs} (which it needs) have no current result; evolve them first")
        if name not in forced and res.result_hash(name) is not None:
            if announce:
                announce(name, "done (cached)")
            continue
        if announce:
            announce(name, "evolving")
        evolve_node(res, name, progress_for(name) if progress_for else None, fresh=name in forced and start is not None)
        evolved.append(name)
    return evolved
