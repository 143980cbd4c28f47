"""The off-board loop's timing: `hevo offboard` driving `hevo virtual-epuck` over a real pseudo-terminal.

For each protocol the virtual e-puck answers with a serial line's timing at 115200 baud (the e-puck's Bluetooth
link) and, as the baseline measured in the same run, with a bare pseudo-terminal's (`--baud 0`).  From the
runner's per-cycle log it prints the p99 of |period - 100 ms| (the target: <= 5 ms), the overruns and the time
of one request/reply exchange.

    python tools/bench_offboard.py [--seconds 20] [--json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TREE = ROOT / "examples" / "tmaze-hybrid" / "tree.yaml"
PROTOCOLS = ("epuck1-binary", "epuck1-ascii", "epuck2")


def measure(protocol: str, baud: int, seconds: float) -> dict:
    virtual = subprocess.Popen(
        [sys.executable, "-m", "hevo.cli", "virtual-epuck", "--env", "solve-maze", "--config", "1", "--baud",
         str(baud)], stdout=subprocess.PIPE, text=True, cwd=ROOT,
    )  # fmt: skip
    port = virtual.stdout.readline().strip()
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "run.jsonl"
        r = subprocess.run(
            [sys.executable, "-m", "hevo.cli", "offboard", str(TREE), "--port", port, "--protocol", protocol,
             "--duration", str(seconds), "--log", str(log)], capture_output=True, text=True, cwd=ROOT,
        )  # fmt: skip
        virtual.communicate(timeout=30)
        if r.returncode != 0:
            raise SystemExit(f"hevo offboard failed ({protocol}, baud {baud}):\n{r.stdout}{r.stderr}")
        rows = [json.loads(line) for line in log.read_text().splitlines()]
    t = np.array([row["t"] for row in rows])
    period_ms = np.diff(t) * 1000
    return {
        "protocol": protocol,
        "baud": baud,
        "cycles": len(rows),
        "p99_jitter_ms": round(float(np.percentile(np.abs(period_ms - 100), 99)), 3),
        "max_jitter_ms": round(float(np.abs(period_ms - 100).max()), 3),
        "overruns": int(sum(row["overrun"] for row in rows[1:])),
        "link_ms_mean": round(float(np.mean([row["link_ms"] for row in rows])), 2),
        "link_ms_max": round(float(np.max([row["link_ms"] for row in rows])), 2),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    results = [measure(p, baud, args.seconds) for p in PROTOCOLS for baud in (115200, 0)]
    if args.json:
        print(json.dumps(results))
        return
    print(f"hevo offboard -> hevo virtual-epuck, 100 ms period, {args.seconds:g} s each")
    print(f"{'protocol':<14} {'line':>8} {'cycles':>6} {'p99 |dT| ms':>11} {'max':>7} {'overruns':>8} "
          f"{'exchange ms':>11} {'max':>7}")  # fmt: skip
    for r in results:
        line = f"{r['baud']}" if r["baud"] else "pty"
        print(f"{r['protocol']:<14} {line:>8} {r['cycles']:>6} {r['p99_jitter_ms']:>11.2f} {r['max_jitter_ms']:>7.2f} "
              f"{r['overruns']:>8} {r['link_ms_mean']:>11.2f} {r['link_ms_max']:>7.2f}")  # fmt: skip
    worst = max(r["p99_jitter_ms"] for r in results if r["baud"])
    print(f"worst p99 jitter at 115200 baud: {worst:.2f} ms (target <= 5 ms): {'met' if worst <= 5 else 'NOT met'}")


if __name__ == "__main__":
    main()
