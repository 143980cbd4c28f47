"""The transfer check: a trained tree post-evaluated in the pymunk world and in the batched simulator over the
same samples — the paper's simulation-against-reality table, with a second physics engine for reality.

In pymunk the tree sees what a robot would give it: raw calibrated IR and ambient values converted by the
on-board input code (hevo/controller/robot_io.py), wheel commands rounded to motor steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hevo.controller.fixed import ONE, steps_per_s
from hevo.controller.program import Controller, Program
from hevo.controller.robot_io import FlashDetector, ir_input, ir_inverse
from hevo.epuck import AMBIENT_INDEX, IR_INDEX
from hevo.evaluate import Subject, posteval_samples
from hevo.robot.virtual import VirtualEpuck
from hevo.sim.kernel import simulate
from hevo.sim.world import SENSORS


@dataclass
class TransferRow:
    config: int
    samples: int
    batched: float  # solve rate
    pymunk: float
    # a task in phases: per phase after the first, the fraction of samples that reached it (rescue: the maze
    # = left the room, the return = found the teammate)
    batched_reached: list[float] = field(default_factory=list)
    pymunk_reached: list[float] = field(default_factory=list)


def run_in_pymunk(prog: Program, robot: VirtualEpuck, steps: int, jbot: bool = True) -> tuple[bool, int]:
    """Whether the tree solved the robot's sample, and the phase it ended in."""
    ctrl = Controller(prog, jbot_compat=jbot)
    inv = ir_inverse(robot.table)
    flashes = (FlashDetector(), FlashDetector())
    speeds = (0, 0)
    for _ in range(steps):
        prox, amb = robot.prox(), robot.ambient()
        x = np.zeros(len(SENSORS))
        for k, i in enumerate(IR_INDEX):
            x[k] = ir_input(inv, prox[i]) / ONE
        x[4] = flashes[0].step(amb[AMBIENT_INDEX[0]]) / ONE
        x[5] = flashes[1].step(amb[AMBIENT_INDEX[1]]) / ONE
        x[6] = 1.0 if robot.near() else 0.0
        robot.step(*speeds)
        if robot.out.status != "running":
            break
        wheels, _ = ctrl.step(x)
        speeds = (steps_per_s(round(wheels[0] * ONE)), steps_per_s(round(wheels[1] * ONE)))
    return robot.out.status == "solved", robot.out.phase


def transfer_check(subject: Subject, per_config: int) -> list[TransferRow]:
    spec, task = subject.config, subject.task
    batch = posteval_samples(subject, per_config)
    params = task.sim_params()
    out, _ = simulate(
        np.zeros((1, 0)), batch, program=subject.program, steps=spec.max_steps, params=params, ir_table=task.ir_table
    )
    solved_batched = task.solved(out)
    robots = [VirtualEpuck(batch, s, params, seed=int(batch.seeds[s] % 2**32), ir_table=task.ir_table)
              for s in range(batch.size)]  # fmt: skip
    runs = [run_in_pymunk(subject.program, r, spec.max_steps, spec.ctrnn.jbot_compat) for r in robots]
    solved_pymunk = np.array([r[0] for r in runs])
    phase_pymunk = np.array([r[1] for r in runs])
    later = range(1, len(task.phases))

    def reached(phase: np.ndarray, m: np.ndarray) -> list[float]:
        return [float((phase[m] >= q).mean()) for q in later]

    return [
        TransferRow(c, int(m.sum()), float(solved_batched[m].mean()), float(solved_pymunk[m].mean()),
                    reached(out.phase, m), reached(phase_pymunk, m))
        for c in task.posteval_configs
        for m in [batch.cfg == c]
    ]  # fmt: skip
