"""Scale-out on a real dask LocalCluster (2 worker processes on loopback): the same results as in-process,
a worker killed mid-run, children before parents."""

import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest
from test_tree import TREE, write

from hevo.cluster import TreeRef, evolve_tree_distributed
from hevo.pipeline import evolve_tree
from hevo.tree import load_tree

distributed = pytest.importorskip("distributed")

SLOWER = TREE.replace(
    "generations: 1, runs: 1, population: 6, elites: 2, samples: 2",
    "generations: 6, runs: 2, population: 12, elites: 2, samples: 4",
).replace("steps: 20", "steps: 60")
COMPARED = ("key", "hash", "genome", "run", "generation", "best_solve_rate", "mean_solve_rate", "history")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def results(d: Path) -> dict:
    return {p.stem: {k: json.loads(p.read_text())[k] for k in COMPARED} for p in sorted(d.glob("*.json"))}


def in_process(tmp_path, text):
    p = write(tmp_path, text, "ref.yaml")
    tree = load_tree(p)
    import dataclasses

    tree = dataclasses.replace(tree, results_dir=tmp_path / "ref-trained", work_dir=tmp_path / "ref-work")
    evolve_tree(tree)
    return results(tmp_path / "ref-trained")


def test_local_cluster_gives_the_in_process_results_children_first(tmp_path, client):
    want = in_process(tmp_path, SLOWER)
    p = write(tmp_path, SLOWER)
    ref = TreeRef(str(p), (), str(tmp_path / "trained"), str(tmp_path / "work"))
    assert evolve_tree_distributed(client, ref, threads=1) == ["left", "back", "top"]
    assert results(tmp_path / "trained") == want
    # children before parents: a parent's run directory appears only after its children's results
    t = {p.stem: p.stat().st_mtime for p in (tmp_path / "trained").glob("*.json")}
    made = {n: min(q.stat().st_mtime for q in (tmp_path / "work" / n).rglob("node.json")) for n in ("back", "top")}
    assert t["left"] <= made["back"] and t["back"] <= made["top"] and t["left"] <= made["top"]
    # everything cached the second time
    assert evolve_tree_distributed(client, ref, threads=1) == []


def test_a_worker_killed_mid_run_still_gives_identical_results(tmp_path, client):
    text = SLOWER.replace("generations: 6", "generations: 14")
    want = in_process(tmp_path, text)
    p = write(tmp_path, text)
    ref = TreeRef(str(p), (), str(tmp_path / "trained"), str(tmp_path / "work"))
    out: dict = {}
    th = threading.Thread(target=lambda: out.setdefault("evolved", evolve_tree_distributed(client, ref, threads=1)))
    th.start()
    killed = None
    deadline = time.time() + 120
    while time.time() < deadline and killed is None:
        busy = {w: ks for w, ks in client.processing().items() if any(str(k).startswith("run-") for k in ks)}
        ckpts = list((tmp_path / "work").rglob("checkpoint.npz"))
        if busy and ckpts:
            worker = next(iter(busy))
            pid = client.run(os.getpid, workers=[worker])[worker]
            os.kill(pid, signal.SIGKILL)
            killed = worker
        time.sleep(0.05)
    th.join(timeout=300)
    assert killed is not None, "no run was caught in progress"
    assert out.get("evolved") == ["left", "back", "top"]
    assert results(tmp_path / "trained") == want
    assert not list((tmp_path / "trained").glob(".*tmp*"))


def test_readme_slurm_config_makes_a_job_script():
    import re

    import yaml

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    data = yaml.safe_load(re.search(r"```yaml\n(queue:.*?)```", text, re.S).group(1))
    assert data.pop("jobs") == 10
    from dask_jobqueue import SLURMCluster

    with SLURMCluster(**data) as cluster:
        script = cluster.job_script()
    assert "#SBATCH -p normal" in script and "#SBATCH -A my-lab" in script
    assert "source ~/hevo/.venv/bin/activate" in script


@pytest.mark.parametrize("spec", ["bogus", "local:x", "local:0", "tcp://127.0.0.1:1"])
def test_bad_cluster_specs_are_clear_errors(tmp_path, spec):
    from click.testing import CliRunner

    from hevo.cli import main

    p = write(tmp_path, TREE)
    r = CliRunner().invoke(main, ["evolve", str(p), "--cluster", spec])
    assert r.exit_code == 2 and "Traceback" not in r.output and "--cluster" in r.output, r.output
