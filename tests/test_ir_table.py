"""`sensors: {ir_table: FILE}`: a measured IR table (hevo calibrate's) used by evolution, in the digest by its
content, and carried to the robot: the generated C, the off-board runner and the virtual e-puck convert the
readings through the same table."""

from pathlib import Path

import numpy as np
import pytest
from conftest import require

from hevo.codegen.emit import generate
from hevo.codegen.harness import build_and_run, reference_run
from hevo.config import ConfigError, load_node
from hevo.controller.fixed import quantise
from hevo.controller.robot_io import ir_inverse
from hevo.evaluate import Subject, evaluate, generation_samples
from hevo.pipeline import Resolver, robot_ir_table
from hevo.sim.tables import default_ir_table, load_ir_table
from hevo.tree import load_tree

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = (ROOT / "hevo/data/epuck_ir_samples.csv").read_text()
NODE = """\
name: fw
task: follow-wall
inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
hidden: 3
steps: 200
sensors: {ir_table: tables/mine.csv}
evolution: {generations: 1, runs: 1, population: 6, elites: 2, samples: 6}
posteval: {samples: 1}
"""


def scaled_table(factor: float) -> str:
    """The shipped table with every raw value scaled: another robot's, brighter or dimmer, sensors."""
    out = []
    for line in SHIPPED.splitlines():
        cells = line.split(",")
        if line.startswith(("avg,", "ref,", "std,")):
            cells = cells[:3] + [f"{float(v) * factor:.4f}" for v in cells[3:]]
        out.append(",".join(cells))
    return "\n".join(out) + "\n"


@pytest.fixture
def node_file(tmp_path):
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "mine.csv").write_text(scaled_table(0.5))
    p = tmp_path / "fw.yaml"
    p.write_text(NODE)
    return p


def test_a_node_evolves_with_its_own_table_and_counts_it_by_content(node_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path / "tables")  # the path is the node file's, not the current directory's
    node = load_node(node_file)
    task = node.make_task()
    assert np.allclose(task.ir_table.avg, 0.5 * default_ir_table().avg)
    shipped = load_node(_write(tmp_path, NODE.replace("sensors: {ir_table: tables/mine.csv}\n", "")))
    sub, sub0 = Subject.primitive(node), Subject.primitive(shipped)
    genomes = np.random.default_rng(3).normal(0, 2, (8, sub.genome_length))
    a = evaluate(sub, genomes, generation_samples(sub, 0, 0), record=6)
    b = evaluate(sub0, genomes, generation_samples(sub0, 0, 0), record=6)
    assert not np.array_equal(a.recording.sensors, b.recording.sensors)  # the table reaches the sensors
    digest = node.digest()
    assert digest != shipped.digest()
    (tmp_path / "tables" / "mine.csv").write_text(scaled_table(0.6))
    assert load_node(node_file).digest() != digest  # another table, another task


def _write(d: Path, text: str, name: str = "n.yaml") -> Path:
    p = d / name
    p.write_text(text)
    return p


def test_a_bad_table_names_the_node_file_and_key(tmp_path):
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "mine.csv").write_text("kind,robot,sensor,d0.0\n")
    with pytest.raises(ConfigError, match=r"n.yaml:6: sensors.ir_table: .*needs one avg row"):
        load_node(_write(tmp_path, NODE))
    with pytest.raises(ConfigError, match=r"sensors.ir_table: .*no such IR table"):
        load_node(_write(tmp_path, NODE.replace("mine.csv", "none.csv")))


def test_the_nodes_of_a_tree_must_share_one_table(tmp_path):
    (tmp_path / "mine.csv").write_text(scaled_table(0.5))
    tree = """\
tree: t
root: top
defaults: {evolution: {generations: 1, runs: 1, population: 6, elites: 2, samples: 2}, posteval: {samples: 1}}
nodes:
  top:
    kind: evolved-arbitrator
    task: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    children: [fw, tl]
    sensors: {ir_table: mine.csv}
  fw: {kind: evolved-primitive, task: follow-wall, inputs: [ir_front_right, ir_right], sensors: {ir_table: mine.csv}}
  tl: {kind: evolved-primitive, task: turn-left, inputs: [ir_front_right, ir_right]}
"""
    with pytest.raises(ConfigError, match=r"evolved with different IR tables .*tl \(the shipped table\)"):
        robot_ir_table(load_tree(_write(tmp_path, tree, "tree.yaml")))
    same = tree.replace(
        "inputs: [ir_front_right, ir_right]}", "inputs: [ir_front_right, ir_right], sensors: {ir_table: mine.csv}}"
    )
    assert np.allclose(robot_ir_table(load_tree(_write(tmp_path, same, "tree.yaml"))).avg, 0.5 * default_ir_table().avg)


def test_the_generated_c_converts_readings_through_the_trees_table(tmp_path):
    require("host")
    (tmp_path / "mine.csv").write_text(scaled_table(0.5))
    prog = Resolver(load_tree(ROOT / "examples/tmaze-hybrid/tree.yaml")).program()
    fp = quantise(prog)
    ir = ir_inverse(load_ir_table(tmp_path / "mine.csv"))
    generate(fp, "mine", tmp_path / "gen", ir=ir)
    run = build_and_run("host", tmp_path / "gen", "hevo_mine", tmp_path / "build", 2024, 2000)
    assert run.hash == reference_run(fp, 2024, 2000, ir=ir).hash
    assert run.hash != reference_run(fp, 2024, 2000).hash  # the shipped table's conversion differs
