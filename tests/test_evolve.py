"""Evolution runs: determinism, checkpoints, kill -9 and resume, learning."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pytest

from hevo.config import load_node
from hevo.controller.ctrnn import Layout
from hevo.evaluate import Subject, evaluate, generation_samples
from hevo.evolve import RunState, evolve_run, prepare_output
from hevo.exits import ExitCode
from hevo.posteval import posteval

SMALL = """\
name: tl
task: turn-left
inputs: [ir_front_right, ir_right, ir_left, ir_front_left]
hidden: 6
steps: 200
evolution: {{generations: {gens}, runs: 1, population: 20, samples: 10, seed: 7}}
posteval: {{samples: 4}}
"""


def small_node(tmp_path, gens=4, algorithm="ga"):
    p = tmp_path / "tl.yaml"
    text = SMALL.format(gens=gens)
    p.write_text(text if algorithm == "ga" else text.replace("seed: 7}", f"seed: 7, algorithm: {algorithm}}}"))
    return load_node(p), p


ALGORITHMS = pytest.mark.parametrize("algorithm", ["ga", "cmaes", "neat"])


def test_kernel_results_do_not_depend_on_threads(tmp_path):
    node, _ = small_node(tmp_path)
    sub = Subject.primitive(node)
    batch = generation_samples(sub, 0, 0)
    g = np.random.default_rng(0).normal(0, 2, (40, Layout(len(node.inputs), node.hidden, 2).genome_length))
    numba.set_num_threads(1)
    a = evaluate(sub, g, batch)
    numba.set_num_threads(2)
    b = evaluate(sub, g, batch)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert np.array_equal(a.fitness, b.fitness) and np.array_equal(a.outcomes.steps, b.outcomes.steps)


@ALGORITHMS
def test_same_seed_same_run_at_1_and_2_threads(tmp_path, algorithm):
    node, _ = small_node(tmp_path, gens=3, algorithm=algorithm)
    states = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        out = tmp_path / f"t{threads}"
        prepare_output(node, out)
        states.append(evolve_run(Subject.primitive(node), 0, out))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert np.array_equal(states[0].population, states[1].population)
    assert np.array_equal(states[0].history["best"], states[1].history["best"])


@ALGORITHMS
def test_resume_from_checkpoint_equals_uninterrupted(tmp_path, algorithm):
    node, _ = small_node(tmp_path, gens=4, algorithm=algorithm)
    full = tmp_path / "full"
    prepare_output(node, full)
    a = evolve_run(Subject.primitive(node), 0, full)
    part = tmp_path / "part"
    prepare_output(node, part)
    short = node.model_copy(update={"evolution": node.evolution.model_copy(update={"generations": 2})})
    evolve_run(Subject.primitive(short), 0, part)
    assert RunState.load(part / "run-00" / "checkpoint.npz").generation == 2
    b = evolve_run(Subject.primitive(node), 0, part)
    assert np.array_equal(a.population, b.population)
    assert np.array_equal(a.history["mean"], b.history["mean"])
    assert (part / "run-00" / "history.csv").read_text().count("\n") == 5


@ALGORITHMS
def test_kill_9_and_resume_equals_uninterrupted(tmp_path, algorithm):
    """A real `hevo evolve` process killed with SIGKILL mid-run, then resumed by the same command."""
    _, cfg = small_node(tmp_path, gens=40, algorithm=algorithm)
    cmd = [sys.executable, "-m", "hevo.cli", "evolve", str(cfg), "--generations", "40"]
    ref = tmp_path / "ref"
    subprocess.run([*cmd, "--out", str(ref)], check=True, capture_output=True)
    out = tmp_path / "killed"
    proc = subprocess.Popen([*cmd, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ckpt = out / "run-00" / "checkpoint.npz"
    deadline = time.time() + 120
    while time.time() < deadline:
        if ckpt.exists() and RunState.load(ckpt).generation >= 3:
            break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    killed_at = RunState.load(ckpt).generation
    assert 3 <= killed_at < 40, "the kill must land mid-run"
    subprocess.run([*cmd, "--out", str(out)], check=True, capture_output=True)
    a, b = RunState.load(ref / "run-00" / "checkpoint.npz"), RunState.load(ckpt)
    assert b.generation == 40
    assert np.array_equal(a.population, b.population) and np.array_equal(a.best_genome, b.best_genome)
    assert np.array_equal(a.history["best"], b.history["best"])
    assert not list(out.rglob(".*tmp*")), "no temporary files are left behind"


def test_a_resumed_run_removes_what_a_writer_killed_mid_write_left(tmp_path):
    """kill -9 can land between a checkpoint's temporary file and its rename; a live writer's file stays."""
    node, _ = small_node(tmp_path, gens=1)
    out = tmp_path / "out"
    prepare_output(node, out)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    d = out / "run-00"
    d.mkdir(parents=True)
    orphan, live = d / f".checkpoint.npz.tmp{dead.pid}", d / f".notes.tmp{os.getpid()}"
    orphan.write_bytes(b"half a checkpoint")
    live.write_bytes(b"being written")
    evolve_run(Subject.primitive(node), 0, out)
    assert not orphan.exists() and live.exists()
    assert RunState.load(d / "checkpoint.npz").generation == 1


def test_small_evolution_learns_turn_left(tmp_path):
    node, _ = small_node(tmp_path, gens=25)
    node = node.model_copy(update={"evolution": node.evolution.model_copy(update={"population": 40, "samples": 15})})
    # the turn mazes whose start faces up the way to go: the others' hard starting poses take longer to learn
    node = node.model_copy(update={"task_options": {"mazes": ["leftturn0", "leftturn1", "leftturn7"]}})
    out = tmp_path / "learn"
    prepare_output(node, out)
    state = evolve_run(Subject.primitive(node), 0, out)
    h = state.history
    assert h["best"][-5:].mean() > 3 * h["mean"][0]  # well above the random-genome baseline
    assert h["mean"][-5:].mean() > 2 * h["mean"][0]
    result = posteval(out)
    assert result["runs"][0]["solve_rate"] > 0.2
    assert json.loads((out / "posteval.json").read_text())["best_run"] == 0


def test_changed_config_refuses_the_old_directory(tmp_path):
    from hevo.config import ConfigError

    node, _ = small_node(tmp_path)
    prepare_output(node, tmp_path / "o")
    other = node.model_copy(update={"hidden": 5})
    with pytest.raises(ConfigError, match="different configuration"):
        prepare_output(other, tmp_path / "o")
    # more generations is the same configuration: the run is extended
    longer = node.model_copy(update={"evolution": node.evolution.model_copy(update={"generations": 9})})
    prepare_output(longer, tmp_path / "o")
    assert Path(tmp_path / "o" / "node.json").exists()


def _damage(kind: str, ckpt: Path) -> None:
    if kind == "empty":
        ckpt.write_bytes(b"")
    elif kind == "truncated":
        ckpt.write_bytes(ckpt.read_bytes()[:300])
    elif kind == "bitflip":
        b = bytearray(ckpt.read_bytes())
        b[len(b) // 2] ^= 0xFF
        ckpt.write_bytes(bytes(b))
    else:  # a readable file whose content is wrong
        with np.load(ckpt) as z:
            d = dict(z)
        if kind == "missing-key":
            d.pop("best_genome")
        elif kind == "nan":
            d["population"][3, 2] = np.nan
        elif kind == "wrong-size":
            d["population"] = d["population"][:5]
        elif kind == "generation":
            d["generation"] = np.int64(99)
        np.savez(ckpt, **d)


@pytest.mark.parametrize("kind", ["empty", "truncated", "bitflip", "missing-key", "nan", "wrong-size", "generation"])
def test_a_damaged_checkpoint_is_reported_and_the_previous_one_resumes_the_same_run(tmp_path, kind, capsys):
    node, _ = small_node(tmp_path, gens=3)
    ref = tmp_path / "ref"
    prepare_output(node, ref)
    want = evolve_run(Subject.primitive(node), 0, ref)
    out = tmp_path / "out"
    prepare_output(node, out)
    short = node.model_copy(update={"evolution": node.evolution.model_copy(update={"generations": 2})})
    evolve_run(Subject.primitive(short), 0, out)
    ckpt = out / "run-00" / "checkpoint.npz"
    assert (out / "run-00" / "checkpoint.prev.npz").is_file()
    _damage(kind, ckpt)
    got = evolve_run(Subject.primitive(node), 0, out)  # warns, resumes from generation 1
    assert "resuming from checkpoint.prev.npz (generation 1)" in capsys.readouterr().err
    assert np.array_equal(got.population, want.population) and got.generation == 3


def test_with_no_good_checkpoint_left_the_error_says_what_to_do(tmp_path):
    from hevo.evolve import CheckpointError

    node, _ = small_node(tmp_path, gens=1)
    out = tmp_path / "out"
    prepare_output(node, out)
    evolve_run(Subject.primitive(node), 0, out)
    (out / "run-00" / "checkpoint.npz").write_bytes(b"")
    with pytest.raises(CheckpointError, match=r"no earlier good checkpoint: remove .*run-00 to start this run again"):
        evolve_run(Subject.primitive(node), 0, out)


def test_a_second_evolve_on_a_locked_directory_is_refused_and_a_stale_lock_taken_over(tmp_path):
    from hevo.config import ConfigError
    from hevo.evolve import run_lock

    out = tmp_path / "out"
    out.mkdir()
    busy = pytest.raises(ConfigError, match=r"another hevo evolve \(pid \d+\) is evolving this node")
    with run_lock(out), busy, run_lock(out):
        pass
    assert not (out / ".lock").exists()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / ".lock").write_text(str(dead.pid))
    with run_lock(out):
        assert (out / ".lock").read_text() == str(os.getpid())


def test_an_unwritable_results_directory_fails_before_evolution_starts(tmp_path):
    from hevo.config import ConfigError
    from hevo.evolve import check_writable

    blocker = tmp_path / "file"
    blocker.write_text("a regular file")
    with pytest.raises(ConfigError, match=r"cannot write checkpoints there"):
        check_writable(blocker / "out", "checkpoints")


def test_result_json_never_holds_nan_tokens():
    from hevo.files import dumps

    text = dumps({"fitness_sd": float("nan"), "runs": [1.5, float("inf"), {"best": float("-inf")}]})
    assert json.loads(text) == {"fitness_sd": None, "runs": [1.5, None, {"best": None}]}
    assert "NaN" not in text and "Infinity" not in text


def test_ctrl_c_ends_an_evolution_with_130_and_it_resumes(tmp_path):
    """SIGINT to a real `hevo evolve`: status 130 (not click's 1, which means DIFFERS), the lock released, and the
    next run finishes from the checkpoint."""
    _, cfg = small_node(tmp_path, gens=40)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "hevo.cli", "evolve", str(cfg), "--generations", "40", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ckpt = out / "run-00" / "checkpoint.npz"
    deadline = time.time() + 120
    while time.time() < deadline and not (ckpt.exists() and RunState.load(ckpt).generation >= 2):
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    text, _ = proc.communicate(timeout=60)
    assert proc.returncode == ExitCode.signalled(signal.SIGINT), text
    assert "interrupted" in text and "Traceback" not in text and "Aborted" not in text
    assert not (out / ".lock").exists()
    assert RunState.load(ckpt).generation < 40, "the signal must land mid-run"
    subprocess.run(cmd, check=True, capture_output=True)
    assert RunState.load(ckpt).generation == 40


def test_the_exit_status_page_lists_every_exit_code():
    text = (Path(__file__).resolve().parents[1] / "docs" / "exit-status.md").read_text()
    rows = dict(re.findall(r"^\| (\d+) \| (\w+) \|", text, re.M))
    assert rows == {str(int(c)): c.name for c in ExitCode}
