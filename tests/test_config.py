"""Bad node files get one clear error: file, line, key, what was expected; exit status 2; no traceback."""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from hevo.cli import main
from hevo.config import ConfigError, load_node

ROOT = Path(__file__).resolve().parents[1]
GOOD = """\
name: fw
task: follow-wall
inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
hidden: 4
steps: 50
evolution:
  generations: 1
  runs: 1
  population: 6
  samples: 2
"""


def run_cli(*args):
    return CliRunner().invoke(main, list(args))


@pytest.mark.parametrize(
    "text, pattern",
    [
        (GOOD.replace("hidden: 4", "hidden: 4\ncolour: red"), r":5: colour: unknown key"),
        (GOOD.replace("hidden: 4", "hidden: four"), r":4: hidden: Input should be a valid integer"),
        (GOOD.replace("ir_left", "ir_back"), r":3: inputs: unknown sensor 'ir_back'; expected some of: ir_front_right"),
        (GOOD.replace("task: follow-wall", "task: fly"), r":2: task: unknown task 'fly'; expected one of: .*exit-room"),
        (GOOD.replace("  samples: 2", "  sampels: 2"), r":10: evolution.sampels: unknown key"),
        (GOOD.replace("name: fw\n", ""), r"name: required key is missing"),
        (GOOD + "task_options: {mazes: [nowhere]}\n", r":11: task_options.mazes: no maze named 'nowhere'"),
        (GOOD + "task_options: {exit_width: 3}\n", r"task_options.exit_width: unknown key"),
        (GOOD.replace("population: 6", "population: 6\n  elites: 9"), r"evolution: elites \(9\) must be fewer"),
        (GOOD.replace("population: 6", "population: 1000000000"), r"evolution.population: Input should be less"),
        (
            GOOD.replace("population: 6", "population: 20000\n  samples: 100").replace("  samples: 2\n", ""),
            r"evolution: population x samples = 2000000 episodes a generation",
        ),  # fmt: skip
        (GOOD.replace("population: 6", "population: 6\n  init_sd: .inf"), r"evolution.init_sd: Input should be a fin"),
        (GOOD + "posteval: {samples: 1000000000}\n", r"posteval.samples: Input should be less than or equal"),
        (
            GOOD.replace("task: follow-wall", "task: exit-room") + "task_options: {side: [1.2, 1.0]}\n",
            r"task_options.side: expected \[low, high\] with low <= high",
        ),  # fmt: skip
        (
            GOOD.replace("task: follow-wall", "task: exit-room") + "task_options: {box_side: [.nan, 0.1]}\n",
            r"task_options.box_side.0: Input should be a finite number",
        ),  # fmt: skip
        (
            GOOD.replace("task: follow-wall", "task: exit-room") + "task_options: {side: [-1.0, 1.0]}\n",
            r"task_options.side: expected sizes above 0 m",
        ),  # fmt: skip
        (
            GOOD.replace("name: fw", "name: fw\nkind: evolved-arbitrator\nchildren: [a, b]"),
            r":2: kind: an evolved-arbitrator needs its children's results, so it lives in a tree file",
        ),  # fmt: skip
        ("name: [unclosed", r":1: not valid YAML"),
        ("- a\n- b\n", r"expected a mapping"),
    ],
)
def test_bad_config_messages(tmp_path, text, pattern):
    p = tmp_path / "node.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_node(p)
    assert str(p) in str(err.value)
    assert re.search(pattern, str(err.value)), str(err.value)
    res = run_cli("evolve", str(p), "--out", str(tmp_path / "o"))
    assert res.exit_code == 2
    assert "Traceback" not in res.output and "error:" in res.output


def test_missing_file():
    res = run_cli("evolve", "/nonexistent/node.yaml")
    assert res.exit_code == 2 and "no such file" in res.output


def test_bad_override_and_threads(tmp_path):
    p = tmp_path / "n.yaml"
    p.write_text(GOOD)
    res = run_cli("evolve", str(p), "--population", "0")
    assert res.exit_code == 2 and "override rejected: --population: Input should be greater than" in res.output
    res = run_cli("evolve", str(p), "--population", "4", "--generations", "1")  # 5 elites by default
    assert (
        res.exit_code == 2
        and "rejected: --generations 1, --population 4: elites (5) must be fewer than population (4)"
        in (" ".join(res.output.split()))
    )
    res = run_cli("evolve", str(p), "--threads", "99")
    assert res.exit_code == 2 and "--threads" in res.output


def test_posteval_of_a_directory_without_results(tmp_path):
    res = run_cli("posteval", str(tmp_path))
    assert res.exit_code == 2 and "no node.json" in res.output


def test_evolve_then_posteval_json(tmp_path):
    p = tmp_path / "n.yaml"
    p.write_text(GOOD)
    out = tmp_path / "o"
    assert run_cli("evolve", str(p), "--out", str(out), "--generations", "2").exit_code == 0
    res = run_cli("posteval", str(out), "--samples", "3", "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["samples_per_config"] == 3 and data["configs"] == 4
    assert 0.0 <= data["runs"][0]["solve_rate"] <= 1.0
    assert 0.0 <= data["fresh_best_solve_rate"] <= 1.0
    assert data["fresh_best_solve_rate"] == data["runs"][data["best_run"]]["fresh_solve_rate"]


def test_posteval_reports_the_rescues_milestones_as_the_paper_did(tmp_path):
    """The monolithic network's figures (paper §5.1) are milestones: left the room, found the teammate, whole task,
    each a mean over runs; posteval keeps them per run, on both sample sets, and the docs' example has real keys."""
    from hevo.evaluate import Subject, evaluate, posteval_samples
    from hevo.evolve import load_run
    from hevo.posteval import milestone_rates

    assert milestone_rates(np.array([0, 1, 2, 2, 1, 0, 0, 2]), ("a", "b")) == [5 / 8, 3 / 8]
    p = tmp_path / "m.yaml"
    p.write_text(
        "name: m\ntask: rescue\ninputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right,"
        " near_robot]\nhidden: 3\nsteps: 400\nevolution: {generations: 1, runs: 2, population: 8, samples: 1}\n"
    )
    out = tmp_path / "o"
    assert run_cli("evolve", str(p), "--out", str(out), "--threads", "1").exit_code == 0
    res = run_cli("posteval", str(out), "--samples", "4", "--json", "--threads", "1")
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["milestones"] == ["left the room", "found the teammate"]
    subject = Subject.primitive(load_node(p))
    fresh = posteval_samples(subject, 4, fresh=True)
    for r in data["runs"]:
        left, found = r["fresh_milestone_rates"]
        assert left >= found >= r["fresh_solve_rate"] and len(r["milestone_rates"]) == 2
        ev = evaluate(subject, load_run(out, r["run"], 8, subject.genome_length).best_genome[None], fresh)
        assert [left, found] == milestone_rates(ev.outcomes.phase, subject.task.milestones)
    mean = [float(np.mean([r["fresh_milestone_rates"][k] for r in data["runs"]])) for k in range(2)]
    assert data["fresh_mean_milestone_rates"] == mean
    text = run_cli("posteval", str(out), "--samples", "4", "--threads", "1").output
    assert "left the room" in text and "mean over runs on fresh samples: left the room" in text
    doc = (ROOT / "docs" / "results.md").read_text()
    example = json.loads(re.search(r"## `posteval.json`.*?```json\n(.*?)```", doc, re.S).group(1))
    assert set(example) <= set(data) and set(example["runs"][0]) <= set(data["runs"][0])


def test_fresh_samples_come_from_another_seed_than_selection_and_training(tmp_path):
    from hevo.evaluate import Subject, generation_samples, posteval_samples

    p = tmp_path / "n.yaml"
    p.write_text(GOOD)
    subject = Subject.primitive(load_node(p))
    select = posteval_samples(subject, 5)
    fresh = posteval_samples(subject, 5, fresh=True)
    assert list(fresh.cfg) == list(select.cfg)  # the same configurations, as many of each
    train = {int(s) for g in range(3) for s in generation_samples(subject, 0, g).seeds}
    assert not set(map(int, fresh.seeds)) & (set(map(int, select.seeds)) | train)
    assert not np.array_equal(fresh.start, select.start) or not np.array_equal(fresh.seeds, select.seeds)


@pytest.mark.parametrize("path", sorted((ROOT / "examples" / "primitives").glob("*.yaml")))
def test_shipped_examples_load(path):
    node = load_node(path)
    assert node.make_task().n_configs >= 1


def test_docs_example_loads(tmp_path):
    text = (ROOT / "docs" / "node-config.md").read_text()
    block = re.search(r"```yaml\n(.*?)```", text, re.S).group(1)
    p = tmp_path / "doc.yaml"
    p.write_text(block)
    node = load_node(p)
    assert node.name == "turn-left" and node.evolution.runs == 10


def test_an_option_left_at_its_old_default_keeps_the_digest(tmp_path):
    # results evolved before `side_openings` existed stay valid while it is at its default; setting it re-evolves
    def digest(extra: str) -> str:
        p = tmp_path / "node.yaml"
        p.write_text(GOOD + extra)
        return load_node(p).digest()

    plain = digest("")
    assert digest("task_options: {side_openings: neutral}\n") == plain
    assert digest("task_options: {side_openings: wrong}\n") != plain
    assert digest("task_options: {end_on_collision: false}\n") != plain


MAZE = (ROOT / "hevo/data/mazes/leftturn0.txt").read_text()


@pytest.mark.parametrize(
    "maze, pattern",
    [
        (MAZE.replace("S;0;1;2;3", "S;0;1;2;0"), r"path 0 starts where it ends"),
        (MAZE.replace("S;0;1;2;3", "S;0;2;3"), r"path 0 goes from cell 0 to cell 2, which is not its neighbour"),
        (MAZE.replace("W;0;-4;1;1;0;0", "W;0;-4;1;1;1;0"), r"from cell 0 to cell 1, which a wall separates"),
        (MAZE.replace("W;-2;-4;1;0;1;1", "W;-2;-4;1;0;1;1\nW;-2;-4;1;0;1;1"), r"cell \(-2, -4\) is given twice"),
        (MAZE + "\nL;1e30;0;0\n", r"coordinate 1e30 must be a finite number"),
        (MAZE + "\nL;nan;0;0\n", r"coordinate nan must be a finite number"),
        (MAZE.replace("W;0;-5;", "W;5000;-5;"), r"beyond 1000 cells"),
    ],
)
def test_invalid_maze_files_are_refused_with_the_line_or_path(tmp_path, maze, pattern):
    (tmp_path / "bad.txt").write_text(maze)
    p = tmp_path / "node.yaml"
    p.write_text(GOOD.replace("task: follow-wall", "task: turn-left") + "task_options: {mazes: [bad.txt]}\n")
    with pytest.raises(ConfigError) as err:
        load_node(p)
    assert re.search(pattern, str(err.value)), str(err.value)


def test_a_binary_maze_file_is_named_as_such(tmp_path):
    (tmp_path / "bad.txt").write_bytes("W;0;0;1;1;1;1\n".encode("utf-16"))
    p = tmp_path / "node.yaml"
    p.write_text(GOOD.replace("task: follow-wall", "task: turn-left") + "task_options: {mazes: [bad.txt]}\n")
    with pytest.raises(ConfigError, match="not a text file"):
        load_node(p)


def test_maze_files_resolve_from_the_node_file_and_count_by_content(tmp_path, monkeypatch):
    sub = tmp_path / "nodes"
    sub.mkdir()
    (sub / "mine.txt").write_text(MAZE)
    p = sub / "node.yaml"
    p.write_text(GOOD.replace("task: follow-wall", "task: turn-left") + "task_options: {mazes: [mine.txt]}\n")
    monkeypatch.chdir(tmp_path)  # not where the maze file is
    node = load_node(p)
    before = node.digest()
    (sub / "mine.txt").write_text(MAZE.replace("W;-2;-4;1;0;1;1", "W;-2;-4;1;0;1;0"))
    assert load_node(p).digest() != before  # an edited maze file is a different task
    (sub / "elsewhere").mkdir()
    moved = sub / "elsewhere" / "node.yaml"
    (sub / "elsewhere" / "mine.txt").write_text((sub / "mine.txt").read_text())
    moved.write_text(p.read_text())
    assert load_node(moved).digest() == load_node(p).digest()  # the same content anywhere: the same digest


@pytest.mark.parametrize(
    "text, pattern",
    [
        (
            "a: &a [x,x,x,x,x,x,x,x,x,x]\n"
            + "".join(f"{n}: &{n} [{','.join(['*' + p] * 10)}]\n" for p, n in zip("abcdefgh", "bcdefghi", strict=True)),
            r"expands to more than 100000 values",
        ),  # fmt: skip
        ("a: " + "[" * 5000 + "]" * 5000 + "\n", r"nested too deeply|nested \d+ levels deep"),
        ("a: " + "[" * 80 + "]" * 80 + "\n", r"nested \d+ levels deep"),
        ("name: fw\x00\n", r"not a text file"),
    ],
)
def test_yaml_reading_is_bounded(tmp_path, text, pattern):
    p = tmp_path / "node.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=pattern):
        load_node(p)


def test_a_tree_file_given_where_a_node_file_is_expected_says_so():
    with pytest.raises(ConfigError, match="this is a tree file"):
        load_node(ROOT / "examples/tmaze-hybrid/tree.yaml")
