"""tools/spread.py: the intervals, the test against a paper's figure and the fresh-post-evaluation draws."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from spread import redraw, two_proportion_p, wilson  # noqa: E402


def test_wilson_interval_matches_the_closed_form_and_holds_the_rate():
    lo, hi = wilson(376, 400)
    assert lo == pytest.approx(0.9123, abs=5e-4) and hi == pytest.approx(0.9594, abs=5e-4)
    for k in (0, 1, 200, 399, 400):
        lo, hi = wilson(k, 400)
        assert 0.0 <= lo <= k / 400 <= hi <= 1.0


def test_two_proportion_test_is_symmetric_and_tells_far_rates_apart():
    assert two_proportion_p(373, 373, 400) == 1.0
    assert two_proportion_p(373, 376, 400) == pytest.approx(two_proportion_p(376, 373, 400))
    assert two_proportion_p(373, 376, 400) == pytest.approx(0.664, abs=1e-3)
    assert two_proportion_p(200, 300, 400) < 1e-12
    assert two_proportion_p(400, 400, 400) == 1.0


def test_redraw_puts_the_best_above_a_figure_only_as_often_as_the_counts_allow():
    n = 400
    assert redraw(np.full(10, n), n, 0.94, 7, 0.89, 2000) == (1.0, 1.0)
    assert redraw(np.full(10, n // 2), n, 0.94, 7, 0.89, 2000) == (0.0, 0.0)
    p_best, p_runs = redraw(np.array([376] + [300] * 9), n, 0.94, 1, 0.89, 20000)
    assert 0.3 < p_best < 0.7 and p_runs > p_best


def _spread(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(ROOT / "tools" / "spread.py"), *args], capture_output=True, text=True, timeout=120
    )


def test_spread_reads_the_shipped_rescue_root_and_rejects_a_node_without_a_result():
    out = _spread(str(ROOT / "examples/rescue/tree.yaml"), "--draws", "2000")
    assert out.returncode == 0, out.stderr
    assert "rescue, 10 runs, 400 post-evaluation samples each" in out.stdout
    assert len([line for line in out.stdout.splitlines() if "% – " in line]) == 10
    assert "on as many samples: p = " in out.stdout
    bad = _spread(str(ROOT / "examples/rescue/tree.yaml"), "--node", "nowhere")
    assert bad.returncode == 2 and "--node nowhere: not an evolved node with a result" in bad.stderr
