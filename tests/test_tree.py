"""tree.yaml: validation errors, Algorithm 1's order and cache (exactly the changed nodes and their ancestors
are recomputed), `--from`, `--only`, `hevo status`, references to another tree, and a small hybrid T-maze
evolution that learns."""

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from hevo.cli import main
from hevo.config import ConfigError
from hevo.pipeline import Resolver, evolve_tree
from hevo.tree import load_tree

ROOT = Path(__file__).resolve().parents[1]
IR = "[ir_front_right, ir_right, ir_left, ir_front_left]"
# the smallest evolution that still runs every stage of the pipeline
DEFAULTS = """\
defaults:
  evolution: {generations: 1, runs: 1, population: 6, elites: 2, samples: 2}
  posteval: {samples: 1}
  steps: 20
  hidden: 2
"""
TREE = f"""\
tree: small
root: top
work: work
{DEFAULTS}nodes:
  top:
    kind: evolved-arbitrator
    task: solve-maze
    inputs: [ir_front_right, ir_right, ir_left, ir_front_left, light_left, light_right]
    children: [left, fw, back]
  back:
    kind: evolved-arbitrator
    task: return-to-room
    inputs: {IR}
    children: [left, tr]
  left:
    kind: evolved-primitive
    task: turn-left
    inputs: {IR}
  fw:
    kind: preprogrammed
    behaviour: follow-wall
  tr:
    kind: preprogrammed
    behaviour: turn-right
    options: {{degrees: 85}}
"""


def write(tmp_path, text=TREE, name="tree.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def states(path):
    res = Resolver(load_tree(path))
    return {n: res.status(n).state for n in load_tree(path).order()}


def test_order_cache_from_only_and_status(tmp_path):
    p = write(tmp_path)
    tree = load_tree(p)
    assert tree.order() == ["left", "fw", "tr", "back", "top"]
    assert states(p) == {"left": "missing", "fw": "done", "tr": "done", "back": "missing", "top": "missing"}
    assert evolve_tree(tree) == ["left", "back", "top"]
    assert set(states(p).values()) == {"done"}
    assert json.loads((tmp_path / "trained" / "top.json").read_text())["children"] == ["left", "fw", "back"]
    assert evolve_tree(load_tree(p)) == []  # everything cached
    # a change to one node: that node and its ancestors only
    p.write_text(TREE.replace("children: [left, tr]", "children: [left, tr]\n    hidden: 3"))
    assert states(p) == {"left": "done", "fw": "done", "tr": "done", "back": "stale", "top": "stale"}
    assert evolve_tree(load_tree(p)) == ["back", "top"]
    # a preprogrammed child's parameters are part of its parents' keys
    p.write_text(TREE.replace("degrees: 85", "degrees: 80"))
    assert evolve_tree(load_tree(p)) == ["back", "top"]
    assert evolve_tree(load_tree(p), start="left") == ["left", "back", "top"]
    assert evolve_tree(load_tree(p), only="back") == []  # --only does not bypass the cache
    (tmp_path / "trained" / "back.json").unlink()
    assert evolve_tree(load_tree(p), only="back") == ["back"]
    assert states(p)["top"] == "done"  # the re-evolved child is the same result: deterministic


def test_only_needs_the_children_and_bad_node_names(tmp_path):
    p = write(tmp_path)
    with pytest.raises(ConfigError, match=r"left \(which it needs\) have no current result"):
        evolve_tree(load_tree(p), only="back")
    with pytest.raises(ConfigError, match="--from nope: .* has no such node"):
        evolve_tree(load_tree(p), start="nope")


def test_cli_status_and_evolve(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    p = write(tmp_path)
    r = CliRunner().invoke(main, ["evolve", str(p), "--only", "left"])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["status", str(p), "--json"])
    got = {n["name"]: n["state"] for n in json.loads(r.output)["nodes"]}
    assert got["left"] == "done" and got["back"] == "missing"
    r = CliRunner().invoke(main, ["evolve", str(p), "--out", "x"])
    assert r.exit_code == 2 and "--out is for a node file" in r.output
    r = CliRunner().invoke(main, ["evolve", str(p), "--only", "left", "--from", "left"])
    assert r.exit_code == 2 and "--only and --from: give one" in r.output
    r = CliRunner().invoke(main, ["evolve", str(p), "--from", "back", "--generations", "1"])
    assert "--from back: re-evolving back, top from scratch" in " ".join(r.output.split()), r.output


@pytest.mark.parametrize(
    "edit, pattern",
    [
        (("children: [left, tr]", "children: [left, ghost]"), r":\d+: nodes.back.children: unknown node 'ghost'"),
        (("children: [left, tr]", "children: [left, top]"), r"cycle top -> back -> top"),
        (("behaviour: follow-wall", "behaviour: moonwalk"), r":\d+: nodes.fw.behaviour: expected one of follow-wall"),
        (("kind: preprogrammed\n    behaviour: follow-wall", "kind: magic"), r"nodes.fw.kind: expected one of"),
        (("options: {degrees: 85}", "options: {degrees: -1}"), r":\d+: nodes.tr.options.degrees: Input should be"),
        (("options: {degrees: 85}", "options: {spin: 1}"), r"nodes.tr.options.spin: unknown key"),
        (("root: top", "root: apex"), r":2: root: expected one of the nodes"),
        (("children: [left, tr]", "children: [left]"), r"nodes.back: an evolved-arbitrator needs at least two"),
        (("task: turn-left", "task: turn-left\n    children: [fw, tr]"), r"nodes.left: children: only an evolved-arb"),
        (("task: return-to-room", "task: return-to-room\n    fitness: derived"), r"valid: derived fitness needs"),
        (("inputs: " + IR + "\n    children: [left, tr]", "inputs: [ir_up]\n    children: [left, tr]"),
         r"nodes.back.inputs: unknown sensor 'ir_up'"),
        (("hidden: 2", "hidden: many"), r":\d+: nodes.top.hidden: Input should be a valid integer"),
        (("tree: small", "tree: small\ncolour: red"), r":2: colour: unknown key"),
        (("task: solve-maze", "task: solve-maze\n    task: rescue"),
         r":\d+: nodes.top.task: key given twice \(first at line \d+\)"),
        (("task: turn-left", "task: turn-left\n    task_options: {end_on_collision: 3}"),
         r":\d+: nodes.left.task_options.end_on_collision: Input should be a valid boolean"),
        (("task: turn-left", "task: turn-left\n    task_options: {mazes: [\"leftturn2:7\"]}"),
         r":\d+: nodes.left.task_options.mazes: 'leftturn2:7': maze 'leftturn2' has 2 path"),
        (("task: turn-left", "task: turn-left\n    task_options: {turn_approach: [0.1]}"),
         r":\d+: nodes.left.task_options.turn_approach: List should have at least 2 items"),
        (("task: turn-left", "task: turn-left\n    start_from: fw"),
         r":\d+: nodes.left.start_from: expected an evolved node of this tree \(top, back\), got 'fw'"),
        (("task: turn-left", "task: turn-left\n    start_from: back"),
         r"nodes.left.start_from: 'back' is an evolved-arbitrator with 4 inputs, 2 hidden neurons and 2 outputs; "
         r"its genome cannot start an evolved-primitive with 4 inputs, 2 hidden neurons and 2 outputs"),
        (("task: turn-left", "task: turn-left\n    start_from: left"),
         r":\d+: nodes.left.start_from: cycle left -> left"),
    ],
)  # fmt: skip
def test_bad_trees_name_file_line_and_key(tmp_path, edit, pattern):
    old, new = edit
    assert old in TREE
    p = write(tmp_path, TREE.replace(old, new, 1))
    with pytest.raises(ConfigError) as err:
        load_tree(p)
    assert str(p) in str(err.value)
    assert re.search(pattern, str(err.value)), str(err.value)
    r = CliRunner().invoke(main, ["status", str(p)])
    assert r.exit_code == 2 and "Traceback" not in r.output


def test_start_from_seeds_every_run_with_the_nodes_genome_and_follows_its_result(tmp_path, monkeypatch):
    """Incremental evolution: the node starting from another is evolved after it, its generation 0 is that
    node's selected genome and mutants of it, and re-evolving that node makes it stale."""
    import hevo.evolve

    tree = TREE.replace("children: [left, fw, back]", "children: [left2, fw, back]") + (
        f"  left2:\n    kind: evolved-primitive\n    task: turn-right\n    start_from: left\n    inputs: {IR}\n"
    )
    p = write(tmp_path, tree)
    assert load_tree(p).order() == ["left", "left2", "fw", "tr", "back", "top"]
    evolve_tree(load_tree(p), only="left")
    assert states(p)["left2"] == "missing"
    seed = np.array(json.loads((tmp_path / "trained" / "left.json").read_text())["genome"])
    seen = []
    evaluate = hevo.evolve.evaluate
    monkeypatch.setattr(hevo.evolve, "evaluate", lambda s, pop, b: seen.append((s, pop.copy())) or evaluate(s, pop, b))
    assert evolve_tree(load_tree(p), only="left2") == ["left2"]
    pop = seen[0][1]
    assert seen[0][0].config.name == "left2" and pop.shape == (6, len(seed))
    assert np.array_equal(pop[0], seed)
    changed = pop[1:] != seed
    assert changed.any(axis=1).sum() >= 3 and changed.mean() < 0.5  # mutants, gene-wise with p = 0.1
    assert evolve_tree(load_tree(p), start="left") == ["left", "left2", "back", "top"]
    assert load_tree(p).ancestors("left") == {"left2", "back", "top"}
    p.write_text(tree.replace("task: turn-left", "task: turn-left\n    evolution: {seed: 1}"))
    evolve_tree(load_tree(p), only="left")  # another genome to start from: left2 is stale
    assert states(p)["left2"] == "stale"


def test_a_node_file_has_no_start_from(tmp_path):
    from hevo.config import load_node

    p = tmp_path / "node.yaml"
    p.write_text(f"name: n\ntask: turn-left\ninputs: {IR}\nstart_from: other\n")
    with pytest.raises(ConfigError, match=r"node.yaml:4: start_from: names a node of a tree"):
        load_node(p)


def test_derived_fitness_validation(tmp_path):
    tree = TREE.replace(
        "task: solve-maze",
        "task: rescue\n    fitness: derived\n    valid: {room: [fw], maze: [left], return: [back, nope]}",
    )
    with pytest.raises(ConfigError, match=r"valid.return: expected some of the children"):
        load_tree(write(tmp_path, tree))
    ok = tree.replace("[back, nope]", "[back, fw]")
    spec = load_tree(write(tmp_path, ok)).nodes["top"]
    assert spec.valid_masks()[:3].tolist() == [0b010, 0b001, 0b110]


def reusing(target: str) -> str:
    """A tree whose arbitrator has a reference to base.yaml's node as a child (`target`: its `node`, `run`)."""
    return f"""\
tree: reuse
root: top
work: work2
{DEFAULTS}nodes:
  top:
    kind: evolved-arbitrator
    task: turn-right
    inputs: {IR}
    children: [borrowed, fw]
  borrowed: {{kind: reference, tree: base.yaml, {target}}}
  fw: {{kind: preprogrammed, behaviour: follow-wall}}
"""


def test_reference_to_another_trees_node(tmp_path):
    write(tmp_path, TREE, "base.yaml")
    other = reusing("node: left")
    p = write(tmp_path, other, "reuse.yaml")
    with pytest.raises(ConfigError, match=r"refers to 'left' of .*base.yaml, which has no current result"):
        evolve_tree(load_tree(p))
    evolve_tree(load_tree(tmp_path / "base.yaml"), only="left")
    assert evolve_tree(load_tree(p)) == ["top"]
    genome = json.loads((tmp_path / "trained" / "left.json").read_text())["genome"]
    prog = Resolver(load_tree(p)).program()
    assert prog.names == ["top", "top/borrowed", "top/fw"]
    start = prog.nodes[1, 6]
    assert np.array_equal(prog.params[start : start + len(genome)], genome)
    bad = other.replace("node: left", "node: right")
    with pytest.raises(ConfigError, match=r"has no node 'right'"):
        load_tree(write(tmp_path, bad, "bad.yaml"))


def test_a_reference_may_name_another_run_of_the_node(tmp_path):
    """`run:` reuses that run's best genome, kept in the result's post-evaluation; the parent's key follows it."""
    write(tmp_path, TREE.replace("runs: 1,", "runs: 2,"), "base.yaml")
    evolve_tree(load_tree(tmp_path / "base.yaml"), only="left")
    result = json.loads((tmp_path / "trained" / "left.json").read_text())
    other_run = 1 - result["run"]
    kept = {x["run"]: x["genome"] for x in result["posteval"]["runs"]}
    assert kept[result["run"]] == result["genome"] and kept[other_run] != result["genome"]
    reuse = reusing(f"node: left, run: {other_run}")
    p = write(tmp_path, reuse, "reuse.yaml")
    res = Resolver(load_tree(p))
    node = res.node("borrowed")
    assert np.array_equal(node.params, kept[other_run])
    named = res.result_hash("borrowed")
    selected = Resolver(load_tree(write(tmp_path, reuse.replace(f", run: {other_run}", ""), "sel.yaml")))
    assert named != selected.result_hash("borrowed")  # a parent evolved over one run is stale over the other
    st = res.status("borrowed")
    assert st.state == "done" and f"left run {other_run} of base.yaml" == st.detail
    named_run = f"node: left, run: {other_run}"
    for bad, msg in (
        ("node: left, run: 2", r"nodes.borrowed.run: expected a run of 'left' \(0 to 1\), got 2"),
        ("node: left, run: -1", r"borrowed.*run"),
        ("node: fw, run: 0", r"not an evolved node"),
    ):
        with pytest.raises(ConfigError, match=msg):
            load_tree(write(tmp_path, reuse.replace(named_run, bad), "bad.yaml"))
    # a result written before every run's genome was kept: a clear error, not a traceback
    for x in result["posteval"]["runs"]:
        del x["genome"]
    (tmp_path / "trained" / "left.json").write_text(json.dumps(result))
    with pytest.raises(ConfigError, match=rf"reuses run {other_run} of 'left'.*does not keep that run's genome"):
        Resolver(load_tree(p)).node("borrowed")
    # as the error says: deleted and evolved again from the kept run directories, it is selected again, the same
    (tmp_path / "trained" / "left.json").unlink()
    assert evolve_tree(load_tree(tmp_path / "base.yaml"), only="left") == ["left"]
    assert Resolver(load_tree(p)).result_hash("borrowed") == named


def test_small_hybrid_tmaze_evolution_improves_over_random(tmp_path):
    text = (ROOT / "examples" / "tmaze-hybrid" / "tree.yaml").read_text()
    text = text.replace("results: trained", f"results: {tmp_path / 'trained'}\nwork: {tmp_path / 'work'}")
    p = write(tmp_path, text)
    tree = load_tree(p)
    from hevo.pipeline import with_overrides

    tree = with_overrides(tree, runs=1, generations=10, population=30, samples=12)
    evolve_tree(tree)
    r = json.loads((tmp_path / "trained" / "solve-maze.json").read_text())
    best, mean = np.array(r["history"]["best"][0]), np.array(r["history"]["mean"][0])
    assert best[-3:].mean() > 2 * mean[0], (best, mean)
    assert r["best_solve_rate"] > 0.05
    assert r["layout"] == [6, 10, 3] and len(r["genome"]) == 213


def test_docs_examples_load_and_match_what_evolve_writes(tmp_path):
    text = (ROOT / "docs" / "tree.md").read_text()
    block = re.search(r"```yaml\n(.*?)```", text, re.S).group(1)
    tree = load_tree(write(tmp_path, block, "doc.yaml"))
    assert tree.order() == ["follow-wall", "turn-left", "turn-right", "solve-maze"]
    assert tree.nodes["solve-maze"].evolution.runs == 10 and tree.nodes["follow-wall"].evolution.generations == 40
    doc = json.loads(re.search(r"`RESULTS/NODE.json`:\n\n```json\n(.*?)```", (ROOT / "docs" / "results.md").read_text(),
                               re.S).group(1))  # fmt: skip
    p = write(tmp_path, TREE)
    evolve_tree(load_tree(p), only="left")
    real = json.loads((tmp_path / "trained" / "left.json").read_text())
    assert set(doc) == set(real)


def test_lowering_runs_selects_among_the_first_runs_only(tmp_path):
    two = TREE.replace("runs: 1,", "runs: 2,")
    p = write(tmp_path, two)
    assert evolve_tree(load_tree(p), only="left") == ["left"]
    p.write_text(TREE)  # runs: 1 again; run 1's directory stays in the same work directory
    assert states(p)["left"] == "stale"
    assert evolve_tree(load_tree(p), only="left") == ["left"]
    r = json.loads((tmp_path / "trained" / "left.json").read_text())
    assert r["run"] == 0 and [s["run"] for s in r["posteval"]["runs"]] == [0]


def test_a_run_with_overrides_never_replaces_the_trees_own_results(tmp_path, monkeypatch):
    """A small run as the README suggests writes its selected results beside the tree's, in a directory named
    by the overrides; status, export and offboard find them again with the same overrides."""
    monkeypatch.chdir(tmp_path)
    p = write(tmp_path)
    assert CliRunner().invoke(main, ["evolve", str(p), "--only", "left"]).exit_code == 0
    own = (tmp_path / "trained" / "left.json").read_bytes()
    small = ["--runs", "1", "--generations", "1", "--population", "4"]
    r = CliRunner().invoke(main, ["evolve", str(p), "--only", "left", *small])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "trained" / "left.json").read_bytes() == own, "the tree's own result was replaced"
    scaled = tmp_path / "trained-generations1-population4-runs1"
    assert (scaled / "left.json").exists() and str(scaled.name) in " ".join(r.output.split())
    r = CliRunner().invoke(main, ["status", str(p), "--json", *small])
    got = {n["name"]: n["state"] for n in json.loads(r.output)["nodes"]}
    assert got["left"] == "done"


@pytest.mark.parametrize("target", ["secret.txt", "other.yaml", "nothing.yaml", "binary.yaml"])
def test_a_reference_reads_only_tree_files_and_never_echoes_another_file(tmp_path, target):
    (tmp_path / "secret.txt").write_text("root:$6$hash:19000:0:99999:7:::\n")
    (tmp_path / "other.yaml").write_text("root: $6$hash\nuser: admin\n")
    (tmp_path / "binary.yaml").write_bytes(b"\xff\xfe\x00\x01secret")
    p = tmp_path / "t.yaml"
    p.write_text(f"tree: t\nroot: a\nnodes:\n  a:\n    kind: reference\n    tree: {target}\n    node: x\n")
    r = CliRunner().invoke(main, ["status", str(p)])
    assert r.exit_code == 2 and "Traceback" not in r.output
    assert "$6$" not in r.output and "admin" not in r.output and "secret" not in r.output.replace(target, "")
    assert f"nodes.a.tree: {target}" in " ".join(r.output.split())


@pytest.mark.parametrize("edit", ["negated", "nan", "inf", "null", "huge"])
def test_a_result_file_is_trusted_only_as_written(tmp_path, edit):
    """A result whose genome was edited (or is not finite) is refused by name, never shown as done."""
    import shutil

    shutil.copytree(ROOT / "examples" / "tmaze-hybrid", tmp_path / "t")
    f = tmp_path / "t" / "trained" / "solve-maze.json"
    r = json.loads(f.read_text())
    g = r["genome"]
    g[:] = {"negated": [-v for v in g], "nan": [float("nan")] * len(g), "inf": [float("inf")] * len(g),
            "null": [None] * len(g), "huge": [1e308] * len(g)}[edit]  # fmt: skip
    f.write_text(json.dumps(r))
    out = CliRunner().invoke(main, ["status", str(tmp_path / "t" / "tree.yaml")])
    assert out.exit_code == 2 and "Traceback" not in out.output
    assert "solve-maze.json" in out.output and (
        "hash" in out.output or "finite" in out.output or "not a hevo" in out.output
    )


@pytest.mark.parametrize(
    "tree",
    [
        "rescue",
        "tmaze-hybrid",
        "cleaning",
        "rescue-fig4",
        "cleaning-fig8",
        "cleaning-fig8-free-press",
        "monolithic-neat",
    ],
)
def test_status_of_the_shipped_trees_fits_80_columns(tree, monkeypatch):
    """Kinds and figures never cut; a done evolved node on one line (a reference or a waiting node's longer
    detail may wrap)."""
    monkeypatch.setenv("COLUMNS", "80")
    r = CliRunner().invoke(main, ["status", str(ROOT / "examples" / tree / "tree.yaml")], terminal_width=80)
    assert r.exit_code == 0, r.output
    lines = r.output.rstrip("\n").splitlines()
    assert max(len(line) for line in lines) <= 80
    rows = {line.split("│")[1].strip(): line for line in lines if line.startswith("│") and line.split("│")[1].strip()}
    t = load_tree(ROOT / "examples" / tree / "tree.yaml")
    res = Resolver(t)
    for name in t.order():
        st = res.status(name)
        cells = [c.strip() for c in rows[name].split("│")[1:-1]]
        assert cells[1] in ("primitive", "arbitrator", "preprogrammed", "reference"), cells  # the kind, whole
        if st.state == "done" and st.kind.startswith("evolved"):
            assert cells[3] == st.detail and cells[4].endswith("%"), cells


@pytest.mark.parametrize(
    "tamper, pattern",
    [
        (lambda r: r.update(genome=[-g for g in r["genome"]]), r"its genome does not match its hash"),
        (lambda r: r["genome"].__setitem__(0, float("nan")), r"not a list of finite genes"),
        (lambda r: r.pop("run"), r"a node result without run"),
        (lambda r: r.update(best_solve_rate=7), r"not a hevo node result"),
    ],
)
def test_a_tampered_result_is_refused_not_trusted(tmp_path, tamper, pattern):
    import shutil

    shutil.copytree(ROOT / "examples/tmaze-hybrid", tmp_path / "t")
    p = tmp_path / "t" / "trained" / "solve-maze.json"
    r = json.loads(p.read_text())
    tamper(r)
    p.write_text(json.dumps(r))
    res = CliRunner().invoke(main, ["status", str(tmp_path / "t" / "tree.yaml")])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert re.search(pattern, " ".join(res.output.split())), res.output


def test_one_jbot_compat_policy_for_the_robot(tmp_path):
    """Export, offboard and replay ask the same question: one accumulator setting for the whole tree."""
    from hevo.config import ConfigError
    from hevo.pipeline import robot_jbot_compat

    assert robot_jbot_compat(load_tree(write(tmp_path))) is True
    off = TREE.replace("    task: turn-left\n", "    task: turn-left\n    ctrnn: {jbot_compat: false}\n")
    with pytest.raises(ConfigError, match="disagree on ctrnn.jbot_compat"):
        robot_jbot_compat(load_tree(write(tmp_path, off)))
    every = DEFAULTS + "  ctrnn: {jbot_compat: false}\n"
    assert robot_jbot_compat(load_tree(write(tmp_path, TREE.replace(DEFAULTS, every)))) is False


def test_scale_finds_the_results_of_overridden_runs_beside_the_tree(tmp_path):
    from hevo.pipeline import Scale

    p = write(tmp_path)
    assert Scale().tree(p).results_dir == tmp_path / "trained"
    assert Scale(runs=2, seed=3).tree(p).results_dir == tmp_path / "trained-runs2-seed3"
    assert Scale(str(tmp_path / "mine"), runs=2).tree(p).results_dir == tmp_path / "mine"
    assert Scale(runs=2).tree(p).nodes["left"].evolution.runs == 2
    assert Scale(runs=2).overrides() == {"runs": 2}


def test_status_counts_the_generations_done_and_estimates_the_rest(tmp_path):
    from hevo.config import load_node
    from hevo.evaluate import Subject
    from hevo.evolve import evolve_run, prepare_output
    from hevo.pipeline import _progress_text, human_duration

    node = load_node(ROOT / "examples" / "primitives" / "turn-left.yaml")
    small = {"runs": 2, "generations": 3, "population": 6, "elites": 2, "samples": 2}
    node = node.model_copy(update={"evolution": node.evolution.model_copy(update=small)})
    one = node.model_copy(update={"evolution": node.evolution.model_copy(update={"generations": 1})})
    prepare_output(one, tmp_path)
    evolve_run(Subject.primitive(one), 0, tmp_path)
    text = _progress_text(node, tmp_path)
    assert re.fullmatch(r"1/6 generations, ~\d+ min left", text), text
    assert [human_duration(s) for s in (5, 150, 7100, 7300)] == ["~1 min", "~2 min", "~118 min", "~2.0 h"]


def test_posteval_scores_a_tree_nodes_runs_so_far(tmp_path, monkeypatch):
    """`hevo posteval TREE.yaml --node NODE` scores the runs there are, finished or not, as selection would."""
    monkeypatch.chdir(tmp_path)
    p = write(tmp_path, TREE.replace("runs: 1,", "runs: 2,"))
    evolve_tree(load_tree(p), only="left")
    shutil.rmtree(next((tmp_path / "work" / "left").iterdir()) / "run-01")  # as if run 1 had not started
    r = CliRunner().invoke(main, ["posteval", str(p), "--node", "left", "--json", "--threads", "1"])
    assert r.exit_code == 0, r.output
    got = json.loads(r.output)
    assert [x["run"] for x in got["runs"]] == [0] and got["best_run"] == 0
    selected = json.loads((tmp_path / "trained" / "left.json").read_text())["posteval"]["runs"][0]
    assert got["runs"][0]["solve_rate"] == selected["solve_rate"]
    for args, msg in (
        ([str(p)], "a tree file needs --node"),
        ([str(p), "--node", "fw"], "no evolved node 'fw'"),
        ([str(p), "--node", "top"], "'top' waits for"),
        (["nothing.yaml", "--node", "left"], "no such result directory or tree file"),
    ):
        r = CliRunner().invoke(main, ["posteval", *args])
        assert r.exit_code != 0 and msg in r.output and "Traceback" not in r.output, r.output
