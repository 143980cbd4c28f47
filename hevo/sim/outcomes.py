"""What a batch of episodes produced: outcomes per episode and the recording of the first ones.  Tasks, the
fitness functions and the tools read these without importing the kernel."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Outcomes:
    """Per episode: cycles used, how it ended, final and closest distance to the goal, collisions.

    Tasks in phases (the rescue: room, maze, return) also get, per phase, the cycles spent in it, the closest
    distance to its waypoint, and the cycles in which the root arbitrator's choice was valid or invalid for it
    (derived fitness).  Single-phase tasks use phase 0 only.
    """

    steps: np.ndarray
    status: np.ndarray
    final_dist: np.ndarray  # to the waypoint of the phase the episode ended in
    min_dist: np.ndarray  # closest to that waypoint
    collisions: np.ndarray
    sample: np.ndarray  # sample index of each episode
    genome: np.ndarray  # genome index of each episode
    phase: np.ndarray  # phase the episode ended in
    phase_steps: np.ndarray  # (E, MAX_PHASES)
    phase_min_dist: np.ndarray  # (E, MAX_PHASES), NaN for phases never entered
    phase_valid: np.ndarray  # (E, MAX_PHASES)
    phase_invalid: np.ndarray  # (E, MAX_PHASES)
    cleaned: np.ndarray  # dust spots cleaned
    crossings: np.ndarray  # moves from one room to the other
    doors_opened: np.ndarray  # button presses that opened the doors
    final_xy: np.ndarray  # (E, 2) where the robot ended (JBotEvolver's path progress, hevo.tasks.fitness)


@dataclass
class Recording:
    """Poses (E_rec, T, 3; NaN after the end), sensor values (E_rec, T, 7) and the active primitive's program
    row (E_rec, T; -1 after the end) of the first episodes."""

    poses: np.ndarray
    sensors: np.ndarray
    leaves: np.ndarray
    # (E_rec, T, 1 + 2 * dust slots): the doors open (1) or closed (0), then each dust slot's spot (x, y), NaN
    # while the slot is empty; NaN after the end
    world: np.ndarray | None = None
