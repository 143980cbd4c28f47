"""Recorded trajectories of fixed genomes, noise off: the simulator's semantics pinned across restructurings.

    python tests/golden.py          # rewrite tests/data/golden-trajectories.npz (only where a rule changed)

Each task's behaviour primitive, a random genome of its shape (seeded), 8 samples, every sensor and wheel
noise off: the poses of every step.  test_sim.py compares today's simulator with the file; the file was written
by the simulator before the IR loop was made branch-free (72085ff), which left it unchanged; it was rewritten
when the goal became JBotEvolver's middle square (three turn-left episodes end 4 steps later, no pose before),
and again when the turn mazes' start heading became JBotEvolver's (turn-left only; follow-wall and exit-room
unchanged), when Exit Room's start moved near the room's centre (exit-room only), and when the turns took path 0
of each maze only (turn-left only: its 8 samples are now mazes leftturn0-7, path 0).
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "tests" / "data" / "golden-trajectories.npz"
TASKS = ("turn-left", "follow-wall", "exit-room")  # no lights: their flash boost draws noise whatever ir_noise says


def trajectories() -> dict[str, np.ndarray]:
    from hevo.config import NodeConfig
    from hevo.evaluate import Subject, generation_samples
    from hevo.sim.kernel import simulate

    out = {}
    for k, task in enumerate(TASKS):
        node = NodeConfig.model_validate(
            {"name": "golden", "task": task, "inputs": ["ir_front_right", "ir_right", "ir_left", "ir_front_left"],
             "hidden": 4, "evolution": {"samples": 8, "seed": 11}}
        )  # fmt: skip
        subject = Subject.primitive(node)
        batch = generation_samples(subject, run=0, generation=k)
        genome = np.random.default_rng(100 + k).normal(0, 2, (1, subject.genome_length))
        params = replace(subject.task.sim_params(), ir_noise=False, wheel_noise=0.0)
        _, rec = simulate(genome, batch, program=subject.program, steps=300, params=params, record=batch.size)
        out[task] = rec.poses
    return out


if __name__ == "__main__":
    FILE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(sys.argv[1] if len(sys.argv) > 1 else FILE, **trajectories())
