"""tools/failures.py and tools/handed.py: where a tree's root fails, how its arbitrator hands each phase over, and
what the handover costs a child."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np

from hevo.controller.program import KIND_ARBITRATOR, KIND_PRIMITIVE, Node, compile_program
from hevo.evaluate import evaluate, posteval_samples
from hevo.pipeline import Resolver, read_result
from hevo.tree import load_tree

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from failures import handoff  # noqa: E402


def _failures(tree: Path, *args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(ROOT / "tools" / "failures.py"), str(tree), *args],
        capture_output=True, text=True, timeout=300, cwd=cwd,
    )  # fmt: skip


def test_root_child_maps_every_leaf_row_to_the_root_child_whose_subtree_holds_it():
    def node(name, children=()):
        kind = KIND_ARBITRATOR if children else KIND_PRIMITIVE
        n = Node(name, kind, [0], 1, children=list(children))
        n.params = np.zeros(n.param_length())
        return n

    prog = compile_program(node("root", [node("a"), node("inner", [node("leaf"), node("leaf2")])]))
    rows = {n.split("/")[-1]: i for i, n in enumerate(prog.names)}
    leaves = np.array([rows["a"], rows["leaf"], rows["leaf2"], -1])
    assert prog.root_child(leaves).tolist() == [0, 1, 1, -1]


def test_handoff_counts_back_to_the_choice_held_at_the_phase_start_or_on_to_the_first_valid_choice():
    chosen = np.array([0, 0, 1, 1, 1, 0, 2, 2])
    assert handoff(chosen, {1}, 3, 5) == -1  # chosen at cycle 2, one before the phase began at 3
    assert handoff(chosen, {2}, 3, 8) == 3  # first valid at cycle 6
    assert handoff(chosen, {2}, 3, 6) is None  # not within the phase
    assert handoff(chosen, {0}, 0, 2) == 0


def own_posteval(tree: Path, name: str) -> np.ndarray:
    """The node's selected genome post-evaluated now, on its own post-evaluation samples (the figure stored in a
    result can come from an older noise generator: the same distribution, other draws)."""
    subject = Resolver(load_tree(tree)).subject(name)
    genome = np.asarray(read_result(load_tree(tree), name)["genome"])[None, :]
    return evaluate(subject, genome, posteval_samples(subject, subject.config.posteval.samples)).solved


def test_the_tool_finds_as_many_failures_as_the_shipped_rescue_tree_post_evaluates():
    tree = ROOT / "examples/rescue/tree.yaml"
    ran = _failures(tree)
    assert ran.returncode == 0, ran.stderr
    out = ran.stdout
    m = re.search(r"(\d+) post-evaluation samples, ([\d.]+)% solved", out)
    n, rate = int(m.group(1)), float(m.group(2)) / 100
    solved = own_posteval(tree, "rescue")
    assert n == solved.size and abs(rate - solved.mean()) < 1e-9 + 0.0005
    fails = int(re.search(r"(\d+) failures", out).group(1))
    assert fails == round(n * (1 - rate))
    counted = [int(v) for v in re.findall(r"^\s+(\d+)\s+(?:room|maze|return)\s", out, re.M)]
    assert sum(counted) == fails
    valid = load_tree(tree).nodes["rescue"].valid  # each phase's handoff names the phase's valid child
    phases = re.findall(r"^\s+(room|maze|return)\s+([a-z-]+)\s+[+-]?\d", out, re.M)
    assert phases == [(phase, kids[0]) for phase, kids in valid.items()]


def test_any_node_is_broken_down_by_configuration_with_each_childs_share():
    tree = ROOT / "examples/rescue/tree.yaml"
    ran = _failures(tree, "--node", "return-to-room")
    assert ran.returncode == 0, ran.stderr
    solved = own_posteval(tree, "return-to-room")[0]
    cfg = Resolver(load_tree(tree)).subject("return-to-room").task.posteval_configs
    rows = re.findall(r"^\s+(all|\d+)\s+(\d+)\s+([\d.]+)%((?:\s+\d+){3})((?:\s+[\d.]+%){3})$", ran.stdout, re.M)
    assert [r[0] for r in rows] == ["all", *map(str, cfg)]
    per = solved.reshape(len(cfg), -1)  # post-evaluation samples come configuration by configuration
    for (_label, n, rate, ends, shares), want in zip(rows, [solved, *per], strict=True):
        assert int(n) == want.size and abs(float(rate) / 100 - want.mean()) <= 0.0005
        assert sum(map(int, ends.split())) == int(n) - round(want.sum())
        assert abs(sum(float(v) for v in shares.replace("%", " ").split()) - 100) <= 0.2
    bad = _failures(tree, "--node", "turn-nowhere")
    assert bad.returncode != 0 and "not an evolved node" in bad.stderr and "Traceback" not in bad.stderr


def test_handed_reproduces_the_own_post_evaluation_and_adds_a_row_per_option_set():
    tree = ROOT / "examples/rescue/tree.yaml"
    out = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "handed.py"), str(tree), "--options", '{"heading_jitter_deg": 0.0}'],
        check=True, capture_output=True, text=True, timeout=300,
    ).stdout  # fmt: skip
    rows = re.findall(r"^\s+([\d.]+)%\s+(\S+)(.*)$", out, re.M)
    assert [(task, opts.strip()) for _, task, opts in rows] == [
        ("solve-maze", ""), ("rescue-maze", ""), ("rescue-maze", '{"heading_jitter_deg": 0.0}')
    ]  # fmt: skip
    assert all(0.0 <= float(r) <= 100.0 for r, _, _ in rows)
    # on its own task, the node's own post-evaluation samples: its recorded solve rate
    own = 100 * own_posteval(tree, "solve-maze").mean()
    assert abs(float(rows[0][0]) - own) <= 0.05 + 1e-9


def test_a_runs_checkpointed_genome_reads_as_the_selected_result_it_became_and_a_missing_one_is_an_error(tmp_path):
    """--run N steps run N's checkpoint: given the selected genome it reports what the selected result does."""
    import shutil

    from hevo.evolve import HISTORY_FIELDS, RunState, run_dir
    from hevo.pipeline import Resolver

    shutil.copytree(ROOT / "examples/rescue", tmp_path / "rescue")
    tree_path = tmp_path / "rescue/tree.yaml"
    selected = read_result(load_tree(tree_path), "rescue")
    genome = np.array(selected["genome"])
    work = tmp_path / Resolver(load_tree(tree_path)).work_dir("rescue")  # runs/ is relative to where it runs
    d = run_dir(work, 3)
    d.mkdir(parents=True)
    history = {k: np.zeros(150) for k in HISTORY_FIELDS}  # a checkpoint's history is as long as its generations
    RunState(150, genome[None].repeat(2, axis=0), genome, 3.5, history).save(d / "checkpoint.npz")

    ran = _failures(tree_path, "--run", "3", cwd=tmp_path)
    assert ran.returncode == 0, ran.stderr
    assert "(run 3, generation 150)" in ran.stdout
    as_selected = _failures(tree_path, cwd=tmp_path).stdout
    assert ran.stdout.split("\n", 1)[1] == as_selected.split("\n", 1)[1]  # the first line names what was stepped
    # the choices table: every phase's shares add up, and the valid child holds most of its phase
    rows = re.findall(r"^\s+(room|maze|return)((?:\s+[\d.]+%)+)\s+([+-][\d.]+)$", ran.stdout, re.M)
    assert [r[0] for r in rows] == ["room", "maze", "return"]
    spec = load_tree(tree_path).nodes["rescue"]
    for phase, shares, term in rows:
        v = [float(x) for x in re.findall(r"([\d.]+)%", shares)]
        assert abs(sum(v) - 100) < 0.3 and len(v) == len(spec.children)
        assert v[spec.children.index(spec.valid[phase][0])] > 50 and -1 <= float(term) <= 1

    missing = _failures(tree_path, "--run", "5", cwd=tmp_path)
    assert missing.returncode != 0 and "Traceback" not in missing.stderr
    assert "run 5 of 'rescue' has no checkpoint" in missing.stderr


def test_let_go_counts_each_failure_after_the_valid_child_was_let_go_once_per_stretch(capsys):
    """A sample that fails in the phase it let go of counts there, with its stretches; one that failed in a later
    phase, or was solved, only counts among the let-go samples."""
    from types import SimpleNamespace

    from failures import let_go_report  # noqa: E402

    out = SimpleNamespace(phase=np.array([1, 1, 2, 1]))
    solved = np.array([False, True, False, False])
    poses = np.zeros((4, 50, 3))
    poses[0, 5] = (0.6, -0.3, 0.0)  # sample 0 first let go at cycle 5, at cell (2, -1) of 0.3 m cells
    let_go = {0: {}, 1: {0: np.array([5, 6, 7, 20, 21]), 1: np.array([3]), 2: np.array([9])}}
    let_go_report(let_go, out, solved, ("room", "maze"), poses, np.full(4, 0.3))
    text = capsys.readouterr().out
    assert re.search(r"^\s+maze\s+1 of 3\s+1 of 1$", text, re.M)  # sample 3 failed in the maze without letting go
    assert re.search(r"^\s+room\s+0 of 0\s+0 of 4$", text, re.M)
    listed = re.findall(r"^\s+#(\d+)\s+maze\s+(\d+)\s+(\d+)\s+\(([+-][\d.]+), ([+-][\d.]+)\)$", text, re.M)
    assert listed == [("0", "5", "2", "+2.0", "-1.0")]


def test_the_shipped_rescue_trees_let_go_table_adds_up_to_its_failures():
    tree = ROOT / "examples/rescue/tree.yaml"
    out = _failures(tree).stdout
    fails = {ph: sum(int(n) for n in re.findall(rf"^\s+(\d+)\s+{ph}\s", out, re.M)) for ph in ("maze", "return")}
    table = dict(
        (ph, (int(a), int(b), int(c), int(d)))
        for ph, a, b, c, d in re.findall(r"^\s+(room|maze|return)\s+(\d+) of (\d+)\s+(\d+) of (\d+)$", out, re.M)
    )
    assert set(table) == {"room", "maze", "return"}
    entered = {"room": 400}
    for ph in ("maze", "return"):
        failed_let_go, n_let_go, failed_others, n_others = table[ph]
        assert failed_let_go + failed_others == fails[ph]  # every failure in the phase is on one side
        listed = re.findall(rf"^\s+#\d+\s+{ph}\s+\d+\s+\d+\s+\(", out, re.M)
        assert len(listed) == failed_let_go
        entered[ph] = n_let_go + n_others
    assert entered["room"] >= entered["maze"] >= entered["return"] > 0
    assert sum(table["room"][1::2]) == 400
