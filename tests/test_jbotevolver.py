"""hevo's simulator held to JBotEvolver d9539d0, the code the paper ran (tools/jbot_compare.py recorded its side).

The evolved Turn Left, Turn Right and Follow Wall of examples/rescue-fig4 (their genomes as recorded), each in
every maze of its task, noise and randomisation off on both sides, hevo's IR sensors reading the reference rows
JBotEvolver's drew.  Where a ray meets an internal end face of JBotEvolver's overlapping wall rectangles, which
hevo merges (docs/simulator.md, "Deviations from JBotEvolver"), the poses drift by millimetres; elsewhere they
agree to the 10^-6 m JBotEvolver printed.
"""

from __future__ import annotations

import numpy as np
import pytest

from tools.jbot_compare import CASES, DATA, hevo_episode

RECORDED = np.load(DATA)
EPISODES = [(task, maze) for task, (_, n, _) in CASES.items() for maze in range(n)]


def _run(task: str, maze: int) -> tuple[dict, dict]:
    k = f"{task}/{maze}"
    jb = {f: RECORDED[f"{k}/{f}"] for f in ("poses", "ir", "fitness")}
    h = hevo_episode(task, maze, RECORDED[f"{k}/genome"], RECORDED[f"{k}/rows"], int(RECORDED[f"{k}/hidden"]),
                     int(RECORDED[f"{k}/steps"]))  # fmt: skip
    return h, jb


@pytest.mark.parametrize("task, maze", EPISODES)
def test_each_episode_ends_as_in_jbotevolver(task, maze):
    h, jb = _run(task, maze)
    assert h["steps"] == len(jb["poses"]), "the episode ends at the same control step"
    assert h["fitness"] == pytest.approx(
        float(jb["fitness"]), abs=2e-3
    )  # f_maze along the path, as TMazeEvaluationFunction
    assert np.abs(h["poses"][:, :2] - jb["poses"][:, :2]).max() < 5e-3


def test_most_episodes_agree_step_for_step_to_the_micrometre():
    exact = []
    for task, maze in EPISODES:
        h, jb = _run(task, maze)
        pos = np.abs(h["poses"][:, :2] - jb["poses"][:, :2]).max()
        ir = np.abs(h["ir"] - jb["ir"]).max()
        exact.append(pos < 2e-6 and ir < 2e-6)
        if exact[-1]:
            assert h["fitness"] == pytest.approx(float(jb["fitness"]), abs=1e-4)
    assert sum(exact) >= 15, f"{sum(exact)} of {len(exact)} episodes identical"
