"""tools/turn_window.py measures a shipped turn primitive by where its parent chooses it."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_turn_window_reports_every_band_and_late_starts_are_harder():
    out = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "turn_window.py"), str(ROOT / "examples/rescue/tree.yaml"),
         "--samples", "50"],
        check=True, capture_output=True, text=True, timeout=300,
    ).stdout  # fmt: skip
    rows = {}
    for line in out.splitlines():
        m = re.match(r"(turn-left|turn-right)\s+(side openings|the others)\s+(.*)", line)
        if m:
            rows[m.group(1), m.group(2)] = [float(v) / 100 for v in re.findall(r"([\d.]+)%", m.group(3))]
    assert set(rows) == {(n, g) for n in ("turn-left", "turn-right") for g in ("side openings", "the others")}
    for rates in rows.values():
        assert len(rates) == 5 and all(0.0 <= r <= 1.0 for r in rates)
    for node in ("turn-left", "turn-right"):  # started past the centre, a turn into the opening is much harder
        side = rows[node, "side openings"]
        assert side[-1] > side[0] + 0.2
