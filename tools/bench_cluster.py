"""Benchmark: a multi-run node on dask LocalClusters of one and of two workers (issue: scale-out).

The node is the rescue tree's Turn Left primitive with 4 runs x 4 generations x 100 genomes x 20 samples.  It is
evolved three times from scratch, into temporary directories: in-process, on `--cluster local:1` (one worker
using every core) and on `--cluster local:2` (two workers sharing them).  Prints wall times and the speed-up of
local:2 over local:1, all measured in this run; the results of the three are checked to be identical.

    python tools/bench_cluster.py [--json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hevo.cluster import TreeRef, evolve_tree_distributed, make_client  # noqa: E402
from hevo.pipeline import evolve_tree, with_overrides  # noqa: E402
from hevo.tree import load_tree  # noqa: E402

TREE = ROOT / "examples" / "rescue" / "tree.yaml"
OVER = (("generations", 4), ("population", 100), ("runs", 4), ("samples", 20))


def genome_of(results: Path) -> list:
    return json.loads((results / "turn-left.json").read_text())["genome"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    seconds, genomes = {}, {}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        tree = with_overrides(load_tree(TREE), **dict(OVER))
        tree = dataclasses.replace(tree, results_dir=tmp / "inproc" / "trained", work_dir=tmp / "inproc" / "work")
        evolve_tree(tree, only="turn-left", start=None)  # also loads the compiled kernel from its cache
        import shutil

        shutil.rmtree(tmp / "inproc")
        t0 = time.perf_counter()
        evolve_tree(tree, only="turn-left")
        seconds["in-process"] = time.perf_counter() - t0
        genomes["in-process"] = genome_of(tree.results_dir)
        for spec in ("local:1", "local:2"):
            client, threads = make_client(spec)
            try:
                client.run(lambda: __import__("hevo.sim.kernel"))  # import in every worker before timing
                ref = TreeRef(str(TREE), OVER, str(tmp / spec / "trained"), str(tmp / spec / "work"))
                t0 = time.perf_counter()
                evolve_tree_distributed(client, ref, only="turn-left", threads=threads)
                seconds[spec] = time.perf_counter() - t0
                genomes[spec] = genome_of(tmp / spec / "trained")
            finally:
                cluster = client.cluster
                client.close()
                cluster.close()
    identical = genomes["local:1"] == genomes["in-process"] == genomes["local:2"]
    result = {
        "workload": "turn-left primitive, 4 runs x 4 generations x 100 genomes x 20 samples, <= 300 cycles",
        "seconds": {k: round(v, 2) for k, v in seconds.items()},
        "speedup_local2_over_local1": round(seconds["local:1"] / seconds["local:2"], 2),
        "identical_results": identical,
    }
    if args.json:
        print(json.dumps(result))
        return
    print(result["workload"])
    for k, v in seconds.items():
        print(f"  {k:10s} {v:6.1f} s")
    print(f"  local:2 over local:1: {result['speedup_local2_over_local1']:.2f}x; identical results: {identical}")


if __name__ == "__main__":
    main()
