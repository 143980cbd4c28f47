"""Fuzzing every file hevo reads and the command line's numeric options: a damaged or hostile input ends in the
reader's own error naming the file, never in a traceback, a hang or a silently different result.

Each test starts from a valid shipped file and mutates it (values replaced by other types and extremes, keys
removed or added, bytes flipped, cut or inserted); hypothesis shrinks any failure to a small example.  Found
and fixed by it: a maze light line without coordinates, a checkpoint claiming generation inf, a checkpoint
with an edited value (now refused by its digest), calibration timings of nan."""

from __future__ import annotations

import copy
import json
import os
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hevo.cli import main
from hevo.config import ConfigError, load_node, read_yaml
from hevo.evolve import CheckpointError, RunState
from hevo.export import check_options
from hevo.pipeline import Resolver, read_result
from hevo.tasks.maze import MazeFileError, load_maze
from hevo.tree import load_tree

ROOT = Path(__file__).resolve().parents[1]
NODE = ROOT / "examples" / "primitives" / "turn-left.yaml"
TREE = ROOT / "examples" / "tmaze-hybrid" / "tree.yaml"
MAZE = ROOT / "hevo" / "data" / "mazes" / "corridor0.txt"

# HEVO_FUZZ_EXAMPLES=5000 searches deeper than the suite's default
FUZZ = settings(
    max_examples=int(os.environ.get("HEVO_FUZZ_EXAMPLES", "150")),
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)

# values of every YAML type, with the extremes that have broken readers before
scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.sampled_from([0, -1, 1, 2**31, 10**9, 10**30]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=40),
    st.sampled_from(["", "x" * 300, "../../etc/passwd", "*/ int x; /*", "\x00", "nan", ".inf", "1e308"]),
)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8),
                      inner, max_size=4), max_leaves=8)  # fmt: skip


def _paths(data, prefix=()):
    """Every place in a parsed document a value sits."""
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, (*prefix, i))


@st.composite
def mutated(draw, original):
    """A copy of `original` with one to three places replaced, removed, or given a new key."""
    data = copy.deepcopy(original)
    for _ in range(draw(st.integers(1, 3))):
        places = [p for p in _paths(data) if p]
        if not places:
            break
        where = draw(st.sampled_from(places))
        parent = data
        for k in where[:-1]:
            parent = parent[k]
        how = draw(st.sampled_from(["replace", "remove", "add"]))
        if how == "replace":
            parent[where[-1]] = draw(values)
        elif how == "remove":
            del parent[where[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=12))] = draw(values)
        else:
            parent.append(draw(values))
    return data


@st.composite
def damaged_bytes(draw, original: bytes):
    """`original` with bytes flipped, cut off, or inserted."""
    b = bytearray(original)
    how = draw(st.sampled_from(["flip", "cut", "insert"]))
    if how == "flip":
        for _ in range(draw(st.integers(1, 8))):
            i = draw(st.integers(0, len(b) - 1))
            b[i] ^= 1 << draw(st.integers(0, 7))
    elif how == "cut":
        b = b[: draw(st.integers(0, len(b) - 1))]
    else:
        i = draw(st.integers(0, len(b)))
        b[i:i] = draw(st.binary(min_size=1, max_size=16))
    return bytes(b)


def _dump(data) -> str:
    return yaml.safe_dump(data, allow_unicode=True, sort_keys=False)


def _names_the_file(exc: Exception, path: Path) -> None:
    assert path.name in str(exc), f"the error does not name {path.name}: {exc}"


def _yaml_of(path: Path):
    return yaml.safe_load(path.read_text())


@FUZZ
@given(data=mutated(_yaml_of(NODE)))
def test_mutated_node_files_load_or_are_refused_by_name(tmp_path, data):
    path = tmp_path / "node.yaml"
    path.write_text(_dump(data))
    try:
        node = load_node(path)
    except ConfigError as exc:
        _names_the_file(exc, path)
        return
    node.digest()  # a node that loads can be keyed and built
    node.make_task()


@FUZZ
@given(data=mutated(_yaml_of(TREE)))
def test_mutated_tree_files_load_or_are_refused_by_name(tmp_path, data):
    path = tmp_path / "tree.yaml"
    path.write_text(_dump(data))
    try:
        tree = load_tree(path)
    except ConfigError as exc:
        _names_the_file(exc, path)
        return
    res = Resolver(tree)  # a tree that loads can be planned and asked for its status
    for name in tree.order():
        res.status(name)


@FUZZ
@given(text=damaged_bytes(NODE.read_bytes()) | damaged_bytes(TREE.read_bytes()))
def test_damaged_yaml_bytes_are_refused_by_name(tmp_path, text):
    path = tmp_path / "damaged.yaml"
    path.write_bytes(text)
    try:
        read_yaml(path)
    except ConfigError as exc:
        _names_the_file(exc, path)


maze_lines = st.lists(
    st.one_of(
        st.sampled_from(MAZE.read_text().splitlines()),
        st.builds(lambda k, f: ";".join([k, *f]), st.sampled_from("WSLB"), st.lists(st.one_of(
            st.integers(-2000, 2000).map(str), st.sampled_from(["nan", "inf", "1e30", "", "x", "-0"])), max_size=8)),
    ),
    max_size=60,
)  # fmt: skip


@FUZZ
@given(lines=maze_lines)
def test_mazes_of_random_lines_load_or_are_refused_by_name(tmp_path, lines):
    path = tmp_path / "maze.txt"
    path.write_text("\n".join(lines) + "\n")
    try:
        maze = load_maze(str(path))
    except MazeFileError as exc:
        _names_the_file(exc, path)
        return
    assert np.isfinite(np.asarray(maze.walls, dtype=float)).all()


@FUZZ
@given(raw=damaged_bytes(MAZE.read_bytes()))
def test_damaged_maze_bytes_load_or_are_refused_by_name(tmp_path, raw):
    path = tmp_path / "maze.txt"
    path.write_bytes(raw)
    try:
        load_maze(str(path))
    except MazeFileError as exc:
        _names_the_file(exc, path)


def _result_tree(tmp_path: Path):
    """A copy of the shipped hybrid T-maze with its trained result, and that result's content."""
    shutil.copy(TREE, tmp_path / "tree.yaml")
    shutil.copytree(TREE.parent / "trained", tmp_path / "trained", dirs_exist_ok=True)  # tmp_path is per test
    tree = load_tree(tmp_path / "tree.yaml")
    return tree, json.loads((tmp_path / "trained" / "solve-maze.json").read_text())


SHIPPED_RESULT = json.loads((TREE.parent / "trained" / "solve-maze.json").read_text())


@FUZZ
@given(data=mutated({k: SHIPPED_RESULT[k] for k in SHIPPED_RESULT if k not in ("history", "posteval")}))
def test_a_tampered_result_is_refused_or_keeps_its_genome(tmp_path, data):
    tree, original = _result_tree(tmp_path)
    path = tmp_path / "trained" / "solve-maze.json"
    path.write_text(json.dumps({**original, **data} if isinstance(data, dict) else data))
    try:
        got = read_result(tree, "solve-maze")
    except ConfigError as exc:
        _names_the_file(exc, path)
        return
    # accepted: then what is run is what was selected
    assert got["genome"] == original["genome"] and got["layout"] == original["layout"]
    status = Resolver(tree).status("solve-maze")
    if status.state == "done":
        assert 0 <= status.best_solve_rate <= 1


@FUZZ
@given(raw=damaged_bytes((TREE.parent / "trained" / "solve-maze.json").read_bytes()))
def test_damaged_result_bytes_are_refused_or_keep_the_genome(tmp_path, raw):
    tree, original = _result_tree(tmp_path)
    path = tmp_path / "trained" / "solve-maze.json"
    path.write_bytes(raw)
    try:
        got = read_result(tree, "solve-maze")
    except ConfigError as exc:
        _names_the_file(exc, path)
        return
    assert got["genome"] == original["genome"]


def _checkpoint(tmp_path: Path) -> tuple[Path, RunState]:
    rng = np.random.default_rng(0)
    state = RunState(
        generation=3,
        population=rng.normal(size=(6, 5)),
        best_genome=rng.normal(size=5),
        best_fitness=0.5,
        history={k: rng.random(3) for k in ("best", "mean", "worst", "steps", "seconds")},
    )
    path = tmp_path / "checkpoint.npz"
    state.save(path)
    return path, state


def _same(a: RunState, b: RunState) -> bool:
    return (
        a.generation == b.generation
        and np.array_equal(a.population, b.population)
        and np.array_equal(a.best_genome, b.best_genome)
        and a.best_fitness == b.best_fitness
        and all(np.array_equal(a.history[k], b.history[k]) for k in a.history)
    )


def test_the_checkpoint_fuzz_starts_from_a_valid_checkpoint(tmp_path):
    path, state = _checkpoint(tmp_path)
    assert _same(RunState.load(path, 6, 5), state)


@st.composite
def damaged_checkpoints(draw):
    """A checkpoint's bytes damaged, or one of its arrays replaced by another shape, type or value."""
    if draw(st.booleans()):
        return "bytes", draw(st.integers(0, 2**32 - 1))
    key = draw(st.sampled_from(["generation", "population", "best_genome", "best_fitness", "history_best"]))
    value = draw(st.sampled_from(["nan", "inf", "empty", "scalar", "3d", "huge", "negative", "strings", "missing"]))
    return key, value


@FUZZ
@given(damage=damaged_checkpoints(), raw=st.data())
def test_damaged_checkpoints_are_refused_or_load_unchanged(tmp_path, damage, raw):
    path, state = _checkpoint(tmp_path)
    key, how = damage
    if key == "bytes":
        path.write_bytes(raw.draw(damaged_bytes(path.read_bytes())))
    else:
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        bad = {"nan": np.full_like(arrays[key], np.nan, dtype=float), "inf": np.full_like(arrays[key], np.inf,
               dtype=float), "empty": np.zeros(0), "scalar": np.float64(1.0), "3d": np.zeros((2, 2, 2)),
               "huge": np.int64(2**62), "negative": np.int64(-4), "strings": np.array(["a", "b"])}  # fmt: skip
        if how == "missing":
            del arrays[key]
        else:
            arrays[key] = bad[how]
        with zipfile.ZipFile(path, "w") as zf:  # written as np.savez writes, without going through RunState
            for k, v in arrays.items():
                with zf.open(f"{k}.npy", "w") as f:
                    np.lib.format.write_array(f, np.asanyarray(v))
    try:
        got = RunState.load(path, 6, 5)
    except CheckpointError as exc:
        _names_the_file(exc, path)
        return
    assert _same(got, state), f"{damage}: a changed checkpoint was trusted"


big_int = st.one_of(st.integers(-(2**70), 2**70), st.sampled_from([-1, 0, 1, 2, 1000, 10**5, 10**6, 10**9]))


@FUZZ
@given(runs=big_int, generations=big_int, population=big_int, samples=big_int, seed=big_int)
def test_status_with_any_overrides_answers_or_refuses_by_option(tmp_path, runs, generations, population, samples,
                                                                 seed):  # fmt: skip
    args = ["--runs", runs, "--generations", generations, "--population", population, "--samples", samples]
    r = CliRunner().invoke(main, ["status", str(TREE), *map(str, args), "--seed", str(seed),
                                  "--results", str(tmp_path / "none")])  # fmt: skip
    assert r.exit_code in (0, 2), r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    if r.exit_code == 2:
        assert "--" in r.output  # names the option it refuses


floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, -0.0, 1e-9, 1e308]))


@FUZZ
@given(period=floats, duration=floats, baud=big_int)
def test_offboard_numeric_options_are_checked_before_the_link(tmp_path, period, duration, baud):
    port = str(tmp_path / "no-such-tty")
    r = CliRunner().invoke(main, ["offboard", str(TREE), "--port", port, "--period", repr(period), "--duration",
                                  repr(duration), "--baud", str(baud)])  # fmt: skip
    assert r.exit_code == 2, r.output  # a bad value, or else the missing port: never a run
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert "error:" in r.output


@FUZZ
@given(robot=st.sampled_from(["epuck1", "epuck2", "epuck3", ""]), budget=st.none() | big_int,
       steps=st.none() | big_int)  # fmt: skip
def test_export_options_are_checked_before_anything_is_built(robot, budget, steps):
    try:
        got = check_options("epuck", robot, budget, steps)
    except ConfigError as exc:
        assert str(exc).startswith("--")
        return
    assert got >= 1 and robot in ("epuck1", "epuck2") and (steps is None or 1 <= steps <= 1_000_000)


@pytest.mark.parametrize("opt", ["--seconds", "--rate"])
@pytest.mark.parametrize("value", ["nan", "inf", "-1", "0"])
def test_calibration_timing_is_checked(tmp_path, opt, value):
    r = CliRunner().invoke(main, ["calibrate", "--port", str(tmp_path / "tty"), "--out", str(tmp_path / "t.csv"),
                                  opt, value])  # fmt: skip
    assert r.exit_code == 2 and f"{opt}" in r.output, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert not (tmp_path / "t.csv").exists()


def _run_dir(tmp_path: Path) -> tuple[Path, dict]:
    from hevo.evolve import prepare_output

    out = tmp_path / "run"
    shutil.rmtree(out, ignore_errors=True)  # tmp_path is shared by the examples of one test
    prepare_output(load_node(NODE), out)
    return out, json.loads((out / "node.json").read_text())


@FUZZ
@given(data=st.data())
def test_a_damaged_run_directory_is_refused_by_every_command_that_reads_it(tmp_path, data):
    from hevo.evolve import prepare_output

    out, record = _run_dir(tmp_path)
    if data.draw(st.booleans()):
        (out / "node.json").write_bytes(data.draw(damaged_bytes((out / "node.json").read_bytes())))
    else:
        (out / "node.json").write_text(json.dumps(data.draw(mutated(record))))
    if data.draw(st.booleans()):
        (out / "posteval.json").write_text(json.dumps(data.draw(mutated({"runs": [{"solve_rate": 0.5}]}))))
    for cmd in (["posteval", str(out)], ["plot", str(out), "--out", str(tmp_path / "f.png")]):
        r = CliRunner().invoke(main, cmd)
        assert r.exit_code == 2, (cmd, r.output)  # damaged, or else no run has finished: never a plot or a score
        assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    try:
        prepare_output(load_node(NODE), out)
    except ConfigError as exc:
        assert "node.json" in str(exc) or "different configuration" in str(exc)


def test_a_directory_name_too_long_for_the_file_system_is_a_clear_error(tmp_path):
    """Found by the tree fuzz: `results:` of 300 characters ended in ENAMETOOLONG deep in `hevo status`."""
    data = _yaml_of(TREE)
    data["results"] = "x" * 300
    path = tmp_path / "tree.yaml"
    path.write_text(_dump(data))
    with pytest.raises(ConfigError, match=r"results: expected a directory path"):
        load_tree(path)
    r = CliRunner().invoke(main, ["status", str(TREE), "--results", str(tmp_path / ("y" * 300))])
    assert r.exit_code == 2 and "File name too long" in r.output, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
