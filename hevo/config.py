"""Node configuration files (`NODE.yaml`): parsing, validation with clear errors, defaults from the paper.

Format and an example: docs/node-config.md.  Every error names the file, the line, the key and what was
expected; nothing here raises anything but `ConfigError` for bad input.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from hevo.files import NotText, read_input_text
from hevo.sim.tables import IRTable, TableError, default_ir_table, load_ir_table
from hevo.sim.world import ACTUATORS, CLEAN_ACTUATOR, MAX_PHASES, SENSORS
from hevo.tasks import TASKS, Task
from hevo.tasks.maze import MazeFileError, is_maze_file, split_entry


class ConfigError(Exception):
    """Bad user input; the message is complete and meant to be printed as it is."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


# Bounds on sizes, so that memory is known to suffice before anything is allocated: the paper's scale is 100
# genomes x 50 samples and 100 post-evaluation samples per configuration.
MAX_EPISODES = 1_000_000  # population x samples of one generation (about 0.2 GB of outcomes)


class Novelty(_Strict):
    """Novelty search as the node's fitness (hevo/novelty.py): final positions, k nearest, an archive."""

    weight: float = Field(1.0, ge=0.0, le=1.0)  # 1: novelty alone; 0.5: half the task's fitness
    k: int = Field(15, ge=1, le=1000)
    archive_rate: float = Field(0.05, ge=0.0, le=1.0)  # each genome's behaviour joins the archive so often
    archive_size: int = Field(5000, ge=1, le=100_000)


class NeatOptions(_Strict):
    """The capacity of a NEAT node's compiled network (hevo/controller/neat_net.py); its most hidden neurons
    are the node's `hidden`."""

    max_links: int = Field(256, ge=1, le=100_000)


NEAT_REVISION = 1  # hevo/strategy.py NEAT_CONFIG and the network's semantics; part of a NEAT node's digest


class Evolution(_Strict):
    """The paper's EA (docs/controller.md), CMA-ES over the same genome, or NEAT (hevo/strategy.py)."""

    # elites and mutation_* are the GA's; init_sd is the GA's and CMA-ES's; neat is NEAT's
    algorithm: Literal["ga", "cmaes", "neat"] = "ga"
    generations: int = Field(100, ge=1, le=1_000_000)
    runs: int = Field(10, ge=1, le=1000)
    population: int = Field(100, ge=2, le=100_000)
    elites: int = Field(5, ge=1)
    samples: int = Field(50, ge=1, le=100_000)
    mutation_rate: float = Field(0.1, ge=0.0, le=1.0)
    mutation_sd: float = Field(1.0, ge=0.0, le=100.0)
    init_sd: float = Field(2.0, ge=0.0, le=100.0)
    seed: int = Field(0, ge=0, lt=2**63)
    novelty: Novelty | None = None  # selection by novelty, alone or blended with the task's fitness
    neat: NeatOptions = Field(default_factory=NeatOptions)

    @model_validator(mode="after")
    def _elites_fit(self) -> Evolution:
        if self.elites >= self.population:
            raise ValueError(f"elites ({self.elites}) must be fewer than population ({self.population})")
        if self.population * self.samples > MAX_EPISODES:
            raise ValueError(
                f"population x samples = {self.population * self.samples} episodes a generation; at most "
                f"{MAX_EPISODES} fit in memory"
            )
        return self


class PostEvaluation(_Strict):
    samples: int = Field(100, ge=1, le=10_000)  # per environment configuration


class CTRNNOptions(_Strict):
    jbot_compat: bool = True


class SensorTables(_Strict):
    """Measured tables the simulator reads instead of the shipped ones (docs/sensor-tables.md)."""

    ir_table: str | None = None  # a CSV as `hevo calibrate` writes it, relative to the file naming it


NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")
MAX_NAME = 64  # a node name becomes a directory, a file and a C identifier


class NodeConfig(_Strict):
    """One evolved node: a CTRNN from `inputs` through `hidden` neurons to the wheels (behaviour primitive) or
    to one output per child (behaviour arbitrator; the highest output picks the active child)."""

    name: str
    kind: Literal["evolved-primitive", "evolved-arbitrator"] = "evolved-primitive"
    task: str
    task_options: dict[str, Any] = Field(default_factory=dict)
    inputs: list[str] = Field(min_length=1)
    hidden: int = Field(10, ge=1, le=64)
    outputs: list[str] = Field(default_factory=lambda: list(ACTUATORS))
    children: list[str] = Field(default_factory=list)
    fitness: Literal["task", "derived"] = "task"
    valid: dict[str, list[str]] = Field(default_factory=dict)  # derived fitness: task phase -> valid children
    steps: int | None = Field(None, ge=1, le=100_000)
    # incremental evolution (tree files only): every run's initial population is this node's selected genome
    # and mutants of it, instead of random genomes; it must be an evolved node of the same network shape
    start_from: str | None = None
    # an arbitrator resets the child it newly chooses (docs/tree.md): its hidden states, and with
    # `reset_outputs` its output accumulators too (hevo 0.1), which JBotEvolver's networks keep (the default)
    reset_outputs: bool = False
    ctrnn: CTRNNOptions = Field(default_factory=CTRNNOptions)
    sensors: SensorTables = Field(default_factory=SensorTables)
    evolution: Evolution = Field(default_factory=Evolution)
    posteval: PostEvaluation = Field(default_factory=PostEvaluation)

    @field_validator("name")
    @classmethod
    def _name(cls, v: str) -> str:
        if not NAME.match(v) or len(v) > MAX_NAME:
            raise ValueError(
                f"expected a name of at most {MAX_NAME} letters, digits, '-' and '_', starting with a letter"
            )
        return v

    @field_validator("task")
    @classmethod
    def _task(cls, v: str) -> str:
        if v not in TASKS:
            raise ValueError(f"unknown task {v!r}; expected one of: {', '.join(sorted(TASKS))}")
        return v

    @field_validator("inputs")
    @classmethod
    def _inputs(cls, v: list[str]) -> list[str]:
        for s in v:
            if s not in SENSORS:
                raise ValueError(f"unknown sensor {s!r}; expected some of: {', '.join(SENSORS)}")
        if len(set(v)) != len(v):
            raise ValueError("a sensor is listed twice")
        return v

    @field_validator("outputs")
    @classmethod
    def _outputs(cls, v: list[str]) -> list[str]:
        if v not in (list(ACTUATORS), [*ACTUATORS, CLEAN_ACTUATOR]):
            raise ValueError(f"a behaviour primitive drives {list(ACTUATORS)}, optionally with {CLEAN_ACTUATOR!r}")
        return v

    @model_validator(mode="after")
    def _shape(self) -> NodeConfig:
        if self.kind == "evolved-arbitrator":
            if len(self.children) < 2:
                raise ValueError("an evolved-arbitrator needs at least two children")
            if len(set(self.children)) != len(self.children):
                raise ValueError("children: a child is listed twice")
        elif self.children:
            raise ValueError("children: only an evolved-arbitrator has children")
        elif self.reset_outputs:
            raise ValueError("reset_outputs: only an evolved-arbitrator resets children")
        if self.fitness == "derived":
            if self.kind != "evolved-arbitrator":
                raise ValueError("fitness: derived fitness rewards an arbitrator's choices; this node has none")
            phases = TASKS[self.task].phases if self.task in TASKS else ()
            if not phases or set(self.valid) != set(phases):
                raise ValueError(
                    f"valid: derived fitness needs the valid children of every phase of task {self.task!r}: "
                    f"{', '.join(phases) or '(it has no phases)'}"
                )
            for phase, kids in self.valid.items():
                bad = [k for k in kids if k not in self.children]
                if bad or not kids:
                    raise ValueError(f"valid.{phase}: expected some of the children {self.children}, got {kids}")
        elif self.valid:
            raise ValueError("valid: only used with fitness: derived")
        if self.evolution.algorithm == "neat" and self.start_from is not None:
            raise ValueError("start_from: a NEAT node starts from NEAT's minimal networks, not from a genome")
        return self

    # -- derived --
    @property
    def depends(self) -> list[str]:
        """The nodes whose results this node's evolution needs: its children, and the node it starts from."""
        return [*self.children, *([self.start_from] if self.start_from else [])]

    @property
    def n_outputs(self) -> int:
        return len(self.children) if self.kind == "evolved-arbitrator" else len(self.outputs)

    def valid_masks(self) -> np.ndarray | None:
        """Per task phase, the bit mask of valid children (derived fitness); None for task fitness."""
        if self.fitness != "derived":
            return None
        masks = np.zeros(MAX_PHASES, dtype=np.int64)
        for q, phase in enumerate(TASKS[self.task].phases):
            for kid in self.valid[phase]:
                masks[q] |= 1 << self.children.index(kid)
        return masks

    @property
    def input_ids(self) -> list[int]:
        return [SENSORS.index(s) for s in self.inputs]

    def ir_table(self) -> IRTable:
        """The IR table this node's simulation reads: `sensors.ir_table`, or the shipped one."""
        path = self.sensors.ir_table
        return default_ir_table() if path is None else load_ir_table(path)

    def make_task(self) -> Task:
        cls = TASKS[self.task]
        return cls(cls.Opts.model_validate(self.task_options), ir_table=self.ir_table())

    @property
    def max_steps(self) -> int:
        return self.steps if self.steps is not None else TASKS[self.task].default_steps

    def resolved(self, for_digest: bool = False) -> dict[str, Any]:
        """The full config with every default filled in (written beside the results); `for_digest` leaves out
        the task options that `Options.digest_omits_default` names while they are at their default."""
        d = self.model_dump()
        d["steps"] = self.max_steps
        opts = self.make_task().opts
        d["task_options"] = opts.digest_dump() if for_digest else opts.model_dump()
        return d

    def digest(self) -> str:
        """Hash of everything that shapes a run's generations (not how many generations or runs)."""
        d = self.resolved(for_digest=True)
        if "mazes" in d["task_options"]:  # a maze file counts by its content, not by where it lies
            d["task_options"]["mazes"] = [_maze_digest(e) for e in d["task_options"]["mazes"]]
        if d["sensors"]["ir_table"] is None:
            d.pop("sensors")  # keeps the digests of results evolved before the option existed
        else:
            d["sensors"]["ir_table"] = _file_digest(d["sensors"]["ir_table"])
        d["evolution"] = {k: v for k, v in d["evolution"].items() if k not in ("generations", "runs")}
        if d["evolution"]["algorithm"] == "ga":
            d["evolution"].pop("algorithm")  # keeps the digests of results evolved before strategies existed
        if d["evolution"]["novelty"] is None:
            d["evolution"].pop("novelty")  # the same for novelty search
        if self.evolution.algorithm == "neat":
            d["evolution"]["neat"]["revision"] = NEAT_REVISION
        else:
            d["evolution"].pop("neat")
        d.pop("posteval")
        if d["start_from"] is None:
            d.pop("start_from")  # keeps the digests of results evolved before incremental evolution existed
        if d["reset_outputs"] or self.kind != "evolved-arbitrator":
            d.pop("reset_outputs")  # keeps the digests of results evolved before the option existed
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def _file_digest(path: str) -> str:
    return f"{Path(path).name}#{hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]}"


def _maze_digest(entry: str) -> str:
    name, k = split_entry(entry)
    if not is_maze_file(name):
        return entry
    return _file_digest(name) + (f":{k}" if k else "")


def anchor_files(data: dict, base: Path) -> dict:
    """The files a node's raw data names (`task_options.mazes` files, `sensors.ir_table`) made absolute from
    `base`, the folder of the file that names them (so a tree or node file works from any current directory)."""
    sensors = data.get("sensors")
    if isinstance(sensors, dict) and isinstance(sensors.get("ir_table"), str):
        data = {**data, "sensors": {**sensors, "ir_table": str((base / sensors["ir_table"]).resolve())}}
    opts = data.get("task_options")
    if not isinstance(opts, dict) or not isinstance(opts.get("mazes"), list):
        return data
    out = []
    for e in opts["mazes"]:
        name, k = split_entry(e) if isinstance(e, str) else (e, "")
        if isinstance(name, str) and is_maze_file(name) and not Path(name).is_absolute():
            e = str((base / name).resolve()) + (f":{k}" if k else "")
        out.append(e)
    return {**data, "task_options": {**opts, "mazes": out}}


class _DuplicateKey(Exception):
    def __init__(self, path: tuple, line: int, first: int) -> None:
        self.path, self.line, self.first = path, line, first


def _line_map(node: yaml.Node, path: tuple = (), out: dict | None = None) -> dict[tuple, int]:
    """Line (1-based) of every key path in a composed YAML document.  Raises _DuplicateKey for a key given twice
    in one mapping: PyYAML would silently keep the last, so half of what the user wrote would be ignored."""
    out = {} if out is None else out
    if isinstance(node, yaml.MappingNode):
        seen: dict = {}
        for k, v in node.value:
            p = (*path, k.value)
            if k.value in seen and k.value != "<<":
                raise _DuplicateKey(p, k.start_mark.line + 1, seen[k.value])
            seen[k.value] = k.start_mark.line + 1
            out[p] = k.start_mark.line + 1
            _line_map(v, p, out)
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            p = (*path, i)
            out[p] = v.start_mark.line + 1
            _line_map(v, p, out)
    return out


MAX_YAML_VALUES = 100_000  # values after alias expansion: aliases cannot make a small file huge
MAX_YAML_DEPTH = 64


def _expanded_size(root: yaml.Node) -> tuple[int, int]:
    """(values after alias expansion, nesting depth) of a composed document, without expanding it: a shared
    (aliased) node is sized once."""
    size: dict[int, tuple[int, int]] = {}
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        if id(node) in size:
            continue
        kids = []
        if isinstance(node, yaml.MappingNode):
            kids = [x for kv in node.value for x in kv]
        elif isinstance(node, yaml.SequenceNode):
            kids = list(node.value)
        if not done:
            stack.append((node, True))
            stack.extend((k, False) for k in kids if id(k) not in size)
            continue
        n = 1 + sum(size[id(k)][0] for k in kids)
        d = 1 + max((size[id(k)][1] for k in kids), default=0)
        size[id(node)] = (min(n, MAX_YAML_VALUES + 1), d)
    return size[id(root)]


def read_yaml(path: str | Path) -> tuple[Any, dict[tuple, int]]:
    """A YAML file's data and the line of every key path, bounded in size, alias expansion and depth so that no
    file can hang or exhaust the reader; every problem is a ConfigError naming the file."""
    p = Path(path)
    try:
        text = read_input_text(p, "a tree or node file")
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{p}: a directory, expected a YAML file") from None
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read ({exc.strerror})") from None
    except NotText as exc:
        raise ConfigError(str(exc)) from None
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        if root is not None:
            values, depth = _expanded_size(root)
            if values > MAX_YAML_VALUES:
                raise ConfigError(f"{p}: expands to more than {MAX_YAML_VALUES} values (through aliases); a tree "
                                  "or node file has far fewer")  # fmt: skip
            if depth > MAX_YAML_DEPTH:
                raise ConfigError(f"{p}: nested {depth} levels deep; a tree or node file needs a few")
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark else ""
        raise ConfigError(f"{p}{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    except RecursionError:
        raise ConfigError(f"{p}: nested too deeply to read; a tree or node file needs a few levels") from None
    try:
        lines = _line_map(root) if root is not None else {}
    except _DuplicateKey as dup:
        key = ".".join(str(x) for x in dup.path)
        raise ConfigError(f"{p}:{dup.line}: {key}: key given twice (first at line {dup.first}); keep one") from None
    return data, lines


def with_evolution(node: NodeConfig, where: str, **over: int | None) -> NodeConfig:
    """The node with command-line overrides of its `evolution` settings (None: not given), checked as the
    file's own values are; a refused one names the option and what was expected."""
    ev = {k: v for k, v in over.items() if v is not None}
    if not ev:
        return node
    data = node.model_dump()
    data["evolution"].update(ev)
    try:
        return NodeConfig.model_validate(data)
    except ValidationError as exc:
        why = []
        for err in exc.errors():
            loc = err["loc"]
            if len(loc) > 1 and loc[0] == "evolution" and loc[1] in ev:
                opt = f"--{loc[1]}"
            elif tuple(loc) == ("evolution",):  # a rule across settings: the overrides that broke it
                opt = ", ".join(f"--{k} {v}" for k, v in ev.items())
            else:
                opt = ".".join(map(str, loc))
            why.append(f"{opt}: {_explain(err)}")
        raise ConfigError(f"{where}: command-line override rejected: {'; '.join(why)}") from None


def _explain(err: dict) -> str:
    kind, msg = err["type"], err["msg"]
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "required key is missing"
    if msg.startswith("Value error, "):
        return msg[len("Value error, ") :]
    got = err.get("input")
    return f"{msg} (got {got!r})" if not isinstance(got, dict | list) else msg


def format_errors(path: Path, exc: ValidationError, lines: dict[tuple, int], prefix: tuple = ()) -> str:
    out = []
    for err in exc.errors():
        loc = (*prefix, *err["loc"])
        line = None
        for n in range(len(loc), -1, -1):
            if loc[:n] in lines:
                line = lines[loc[:n]]
                break
        key = ".".join(str(x) for x in loc) or "(top level)"
        where = f"{path}:{line}" if line else str(path)
        out.append(f"{where}: {key}: {_explain(err)}")
    return "\n".join(out)


def load_node(path: str | Path) -> NodeConfig:
    """Parse and validate a node file; raise ConfigError with every problem found."""
    p = Path(path)
    data, lines = read_yaml(p)
    if not isinstance(data, dict):
        raise ConfigError(f"{p}: expected a mapping of keys (name, task, inputs, ...) at the top level")
    if "nodes" in data and "root" in data:
        raise ConfigError(f"{p}: this is a tree file (it has `nodes:` and `root:`); expected a node file")
    try:
        node = NodeConfig.model_validate(anchor_files(data, p.parent))
    except ValidationError as exc:
        raise ConfigError(format_errors(p, exc, lines)) from None
    if node.start_from is not None:
        line = lines.get(("start_from",), "?")
        raise ConfigError(f"{p}:{line}: start_from: names a node of a tree; a node file has none")
    if node.kind == "evolved-arbitrator":
        line = lines.get(("kind",), "?")
        raise ConfigError(f"{p}:{line}: kind: an evolved-arbitrator needs its children's results, so it lives in a "
                          "tree file (docs/tree.md); a node file holds one behaviour primitive")  # fmt: skip
    try:
        node.make_task()
    except ValidationError as exc:
        raise ConfigError(format_errors(p, exc, lines, prefix=("task_options",))) from None
    except MazeFileError as exc:
        line = lines.get(("task_options", "mazes"))
        raise ConfigError(f"{p}:{line}: task_options.mazes: {exc}" if line else f"{p}: {exc}") from None
    except TableError as exc:
        line = lines.get(("sensors", "ir_table"), "?")
        raise ConfigError(f"{p}:{line}: sensors.ir_table: {exc}") from None
    return node
