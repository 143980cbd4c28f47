"""`tree.yaml`: one file describing every node of a hierarchical controller (paper §3, Algorithm 1).

Format and examples: docs/tree.md.  Parsing validates everything a run would trip over later — unknown kinds,
keys, sensors, tasks and behaviours, unknown or repeated children, cycles, referenced trees and nodes that do not
exist — and reports each problem as `file:line: key: what was expected`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from hevo.config import MAX_NAME, NAME, ConfigError, NodeConfig, anchor_files, format_errors, read_yaml
from hevo.controller.preprogrammed import BEHAVIOURS, Behaviour, behaviour_from
from hevo.sim.tables import TableError
from hevo.tasks.maze import MazeFileError

KINDS = ("evolved-primitive", "evolved-arbitrator", "preprogrammed", "reference")


MAX_PATH, MAX_PART = 1024, 255  # a results or work directory: what Linux file systems take


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class TreeHeader(_Strict):
    tree: str
    root: str
    results: str = "trained"  # selected result of each node, relative to the tree file
    work: str | None = None  # run directories (default: runs/TREE under the current directory)
    defaults: dict[str, Any] = Field(default_factory=dict)  # merged into every evolved node
    nodes: dict[str, dict[str, Any]]

    @field_validator("results", "work")
    @classmethod
    def _a_path(cls, v: str | None) -> str | None:
        """A directory the file system can hold: checked here, not by an OSError deep in a run."""
        if v is None:
            return v
        parts = Path(v).parts
        if not v or "\x00" in v or len(v) > MAX_PATH or any(len(q.encode()) > MAX_PART for q in parts):
            raise ValueError(f"expected a directory path (at most {MAX_PATH} characters, {MAX_PART} bytes a part)")
        return v


class PreprogrammedConfig(_Strict):
    name: str
    kind: Literal["preprogrammed"]
    behaviour: str
    options: dict[str, Any] = Field(default_factory=dict)

    def make(self) -> Behaviour:
        return behaviour_from({"behaviour": self.behaviour, **self.options})


class ReferenceConfig(_Strict):
    """An already-trained controller from another tree (paper §7 reuses "Turn Right" of the rescue tree)."""

    name: str
    kind: Literal["reference"]
    tree: str  # path of the other tree.yaml, relative to this file
    node: str | None = None  # default: the same name
    # default: the selected run; another run's best genome (kept in the node's post-evaluation) is a deviation to
    # label, e.g. when the selected one does not do what the reuse needs
    run: int | None = Field(default=None, ge=0)


NodeSpec = NodeConfig | PreprogrammedConfig | ReferenceConfig


@dataclass
class Tree:
    path: Path
    name: str
    root: str
    nodes: dict[str, NodeSpec]
    results_dir: Path
    work_dir: Path
    references: dict[str, tuple[Tree, str]] = field(default_factory=dict)  # node -> (other tree, its node)

    def depends(self, name: str) -> list[str]:
        """The nodes evolved before `name`: its children and the node it starts from (`start_from`)."""
        spec = self.nodes[name]
        return spec.depends if isinstance(spec, NodeConfig) else []

    def order(self) -> list[str]:
        """Every node the root depends on, each after the nodes it depends on (each once)."""
        out: list[str] = []

        def visit(n: str) -> None:
            for c in self.depends(n):
                visit(c)
            if n not in out:
                out.append(n)

        visit(self.root)
        return out

    def ancestors(self, name: str) -> set[str]:
        return {n for n in self.order() if n != name and name in self.descendants(n)}

    def descendants(self, name: str) -> set[str]:
        out: set[str] = set()
        stack = list(self.depends(name))
        while stack:
            c = stack.pop()
            if c not in out:
                out.add(c)
                stack.extend(self.depends(c))
        return out


def _check_start(spec: NodeConfig, nodes: dict[str, NodeSpec], where: str) -> list[str]:
    """`start_from` must name an evolved node whose genome fits this node's network."""
    key = f"{where}: nodes.{spec.name}.start_from"
    seed = nodes.get(spec.start_from or "")
    if not isinstance(seed, NodeConfig):
        evolved = [n for n, s in nodes.items() if isinstance(s, NodeConfig) and n != spec.name]
        return [f"{key}: expected an evolved node of this tree ({', '.join(evolved)}), got {spec.start_from!r}"]
    if seed.evolution.algorithm == "neat":
        return [f"{key}: {seed.name!r} is a NEAT network; only a CTRNN's genome can start another node"]
    mine = (spec.kind, len(spec.inputs), spec.hidden, spec.n_outputs)
    theirs = (seed.kind, len(seed.inputs), seed.hidden, seed.n_outputs)
    if mine != theirs:
        shape = "{} with {} inputs, {} hidden neurons and {} outputs"
        return [f"{key}: {seed.name!r} is an {shape.format(*theirs)}; its genome cannot start an {shape.format(*mine)}"]
    return []


def _deep_merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def is_tree_file(path: str | Path) -> bool:
    data, _ = read_yaml(path)
    return isinstance(data, dict) and "nodes" in data


def load_tree(path: str | Path, _seen: tuple[Path, ...] = ()) -> Tree:
    """Parse and validate a tree file; raise ConfigError listing every problem found."""
    p = Path(path)
    data, lines = read_yaml(p)
    if not isinstance(data, dict):
        raise ConfigError(f"{p}: expected a mapping with keys tree, root, nodes at the top level")
    try:
        head = TreeHeader.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_errors(p, exc, lines)) from None

    def where(*key: Any) -> str:
        for n in range(len(key), 0, -1):
            if key[:n] in lines:
                return f"{p}:{lines[key[:n]]}"
        return str(p)

    errors: list[str] = []
    nodes: dict[str, NodeSpec] = {}
    references: dict[str, tuple[Tree, str]] = {}
    if not NAME.match(head.tree) or len(head.tree) > MAX_NAME:
        errors.append(f"{where('tree')}: tree: expected a name of at most {MAX_NAME} letters, digits, '-' and '_'")
    for name, raw in head.nodes.items():
        key = ("nodes", name)
        if not isinstance(name, str) or not NAME.match(name) or len(name) > MAX_NAME:
            errors.append(f"{where(*key)}: nodes.{str(name)[:MAX_NAME]!r}: expected a name of at most {MAX_NAME} "
                          "letters, digits, '-' and '_', starting with a letter")  # fmt: skip
            continue
        if not isinstance(raw, dict):
            errors.append(f"{where(*key)}: nodes.{name}: expected a mapping with at least `kind`")
            continue
        kind = raw.get("kind")
        if kind not in KINDS:
            errors.append(f"{where(*key, 'kind')}: nodes.{name}.kind: expected one of {', '.join(KINDS)}, got {kind!r}")
            continue
        body = {"name": name, **raw}
        try:
            if kind == "preprogrammed":
                spec = PreprogrammedConfig.model_validate(body)
                if spec.behaviour not in BEHAVIOURS:
                    errors.append(
                        f"{where(*key, 'behaviour')}: nodes.{name}.behaviour: expected one of {', '.join(BEHAVIOURS)}"
                    )
                    continue
                try:
                    spec.make()
                except ValidationError as exc:
                    errors.append(format_errors(p, exc, lines, prefix=(*key, "options")))
                    continue
                except ValueError as exc:
                    errors.append(f"{where(*key, 'options')}: nodes.{name}.options: {exc}")
                    continue
            elif kind == "reference":
                spec = ReferenceConfig.model_validate(body)
            else:
                spec = NodeConfig.model_validate(anchor_files(_deep_merge(head.defaults, body), p.parent))
                try:
                    spec.make_task()
                except ValidationError as exc:
                    errors.append(format_errors(p, exc, lines, prefix=(*key, "task_options")))
                    continue
        except ValidationError as exc:
            errors.append(format_errors(p, exc, lines, prefix=key))
            continue
        except MazeFileError as exc:
            errors.append(f"{where(*key, 'task_options', 'mazes')}: nodes.{name}.task_options.mazes: {exc}")
            continue
        except TableError as exc:
            errors.append(f"{where(*key, 'sensors', 'ir_table')}: nodes.{name}.sensors.ir_table: {exc}")
            continue
        nodes[name] = spec
    if errors:
        raise ConfigError("\n".join(errors))

    if head.root not in nodes:
        raise ConfigError(f"{where('root')}: root: expected one of the nodes ({', '.join(nodes)}), got {head.root!r}")
    for name, spec in nodes.items():
        if isinstance(spec, NodeConfig):
            for c in spec.children:
                if c not in nodes:
                    errors.append(f"{where('nodes', name, 'children')}: nodes.{name}.children: unknown node {c!r}")
            if spec.start_from is not None:
                errors.extend(_check_start(spec, nodes, where("nodes", name, "start_from")))
    if errors:
        raise ConfigError("\n".join(errors))
    # cycles: a depth-first walk that meets a node on its own path
    state: dict[str, int] = {}

    def walk(n: str, trail: list[str]) -> None:
        state[n] = 1
        spec = nodes[n]
        for c in spec.depends if isinstance(spec, NodeConfig) else []:
            if state.get(c) == 1:
                cyc = " -> ".join([*trail[trail.index(c) :], c]) if c in trail else f"{n} -> {c}"
                key = "children" if c in spec.children else "start_from"
                raise ConfigError(f"{where('nodes', n, key)}: nodes.{n}.{key}: cycle {cyc}")
            if state.get(c) is None:
                walk(c, [*trail, c])
        state[n] = 2

    for n in nodes:
        if n not in state:
            walk(n, [n])
    # references: the other tree must load and hold the node
    for name, spec in nodes.items():
        if isinstance(spec, ReferenceConfig):
            other_path = (p.parent / spec.tree).resolve()
            key = f"{where('nodes', name, 'tree')}: nodes.{name}.tree: {spec.tree}"
            if other_path.suffix not in (".yaml", ".yml"):
                raise ConfigError(f"{key}: expected a tree file (TREE.yaml)")
            if not other_path.is_file():
                raise ConfigError(f"{key}: no such tree file")
            try:  # known to be a tree before any of its content is shown: a foreign file is never echoed
                tree_like = is_tree_file(other_path)
            except ConfigError:
                tree_like = False
            if not tree_like:
                raise ConfigError(f"{key}: not a tree file (a YAML mapping with `nodes:`)")
            if other_path in _seen or other_path == p.resolve():
                raise ConfigError(f"{where('nodes', name, 'tree')}: nodes.{name}.tree: trees reference each other")
            other = load_tree(other_path, (*_seen, p.resolve()))
            target = spec.node or name
            if target not in other.nodes:
                raise ConfigError(
                    f"{where('nodes', name, 'node')}: nodes.{name}: tree {other_path} has no node {target!r} "
                    f"(it has {', '.join(other.nodes)})"
                )
            if spec.run is not None:
                tspec = other.nodes[target]
                if not isinstance(tspec, NodeConfig):
                    raise ConfigError(f"{where('nodes', name, 'run')}: nodes.{name}.run: {target!r} of {other_path} "
                                      f"is not an evolved node; only evolved nodes have runs")  # fmt: skip
                if spec.run >= tspec.evolution.runs:
                    raise ConfigError(f"{where('nodes', name, 'run')}: nodes.{name}.run: expected a run of {target!r} "
                                      f"(0 to {tspec.evolution.runs - 1}), got {spec.run}")  # fmt: skip
            references[name] = (other, target)
    work = Path(head.work) if head.work else Path("runs") / head.tree
    return Tree(
        path=p,
        name=head.tree,
        root=head.root,
        nodes=nodes,
        results_dir=p.parent / head.results,
        work_dir=work if work.is_absolute() or head.work is None else p.parent / work,
        references=references,
    )
