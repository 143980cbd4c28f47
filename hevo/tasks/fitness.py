"""The paper's fitness functions, computed from episode outcomes (vectorised over episodes).

C is the maximum number of control cycles, c the cycles used, D the sample's reference distance
(`SampleBatch.goal_dist`) and d a distance to the goal point.
"""

from __future__ import annotations

import numpy as np

from hevo.sim.outcomes import Outcomes
from hevo.sim.world import COLLIDED, REACHED_GOAL, WRONG_WAY


def f_maze(out: Outcomes, goal_dist: np.ndarray, max_steps: int, progress: np.ndarray | None = None) -> np.ndarray:
    """Paper §5.2.2: 1 + (C-c)/C at the destination; (D-d)/(3D) after a collision or a wrong path, d being the
    final distance to the destination; 0 when time expired.

    With `progress` (per episode, `path_progress`), as JBotEvolver's TMazeEvaluationFunction scored it: D and d
    measured along the maze path, so a failed sample scores progress / 3; c the cycle in which the robot
    arrived counted from 0 (the time JBotEvolver's simulator reports); and time expired scores the progress,
    where the paper's text gives 0.  Without it, the text's cases with d the straight distance to the
    destination and c the cycles used (hevo 0.1)."""
    c = out.steps
    big_c = float(max_steps)
    if progress is not None:
        reached, failed, expired = 1.0 + (big_c - (c - 1)) / big_c, progress / 3.0, progress
    else:
        reached, failed, expired = 1.0 + (big_c - c) / big_c, (goal_dist - out.final_dist) / (3.0 * goal_dist), 0.0
    return np.where(
        out.status == REACHED_GOAL,
        reached,
        np.where((out.status == COLLIDED) | (out.status == WRONG_WAY), failed, expired),
    )


def path_progress(final_xy: np.ndarray, path: np.ndarray) -> np.ndarray:
    """JBotEvolver's progress along a maze path (TMazeEvaluationFunction.getProgress), per episode.

    `path` (E, K, 2): the centres of the path's squares from the start to the destination, NaN-padded.  Each
    square's distance to the destination is summed along the path in |dx| + |dy| steps; the robot's remaining
    distance is that of the square after its nearest one (the nearest itself if it is the destination) plus
    the straight distance to that square's centre; progress = (D - remaining) / D, D the first square's."""
    valid = ~np.isnan(path[..., 0])
    last = valid.sum(axis=1) - 1
    step = np.abs(np.diff(np.nan_to_num(path), axis=1)).sum(axis=2) * (valid[:, 1:] & valid[:, :-1])
    to_finish = np.concatenate([np.cumsum(step[:, ::-1], axis=1)[:, ::-1], np.zeros((len(path), 1))], axis=1)
    dist = np.where(valid, np.hypot(*(path - final_xy[:, None, :]).transpose(2, 0, 1)), np.inf)
    e = np.arange(len(path))
    nxt = np.minimum(dist.argmin(axis=1) + 1, last)
    remaining = to_finish[e, nxt] + dist[e, nxt]
    total = np.maximum(to_finish[:, 0], 1e-9)
    return (total - remaining) / total


def f_exit_room(out: Outcomes, goal_dist: np.ndarray, max_steps: int) -> np.ndarray:
    """Paper §5.2.1: 5 + (C-c)/C if the exit was found, else (D-d)/D with d the closest the robot came to the
    exit and D the distance from the room's centre to the exit."""
    big_c = float(max_steps)
    found = 5.0 + (big_c - out.steps) / big_c
    return np.where(out.status == REACHED_GOAL, found, (goal_dist - out.min_dist) / goal_dist)


def f_derived(out: Outcomes, completed: np.ndarray, n_phases: int, max_steps: int) -> np.ndarray:
    """Paper §5.2.3: sum over the started sub-tasks s of (t_s - w_s) / T_s, t_s and w_s the cycles in which the
    arbitrator chose a valid / an invalid child while in sub-task s and T_s the cycles spent in it; plus the
    time bonus (C - c) / C when the whole task was completed."""
    t_s = out.phase_steps[:, :n_phases].astype(np.float64)
    started = t_s > 0
    share = np.where(started, (out.phase_valid[:, :n_phases] - out.phase_invalid[:, :n_phases]) / np.maximum(t_s, 1), 0)
    bonus = np.where(completed, (max_steps - out.steps) / float(max_steps), 0.0)
    return share.sum(axis=1) + bonus


MONOLITHIC_BONUS = (1.0, 3.0, 5.0)


def f_monolithic(
    out: Outcomes, waypoint_dist: np.ndarray, n_phases: int, bonus: tuple[float, ...] = MONOLITHIC_BONUS
) -> np.ndarray:
    """Paper §5.1: per intermediate point i (room exit, teammate, back in the room) a bonus beta_i once reached,
    and for the point being worked towards the gradient (D_i - d_i) / D_i, D_i the distance from the previous
    point and d_i the closest the robot came.  Reaching a point counts beta_i + 1 (the full gradient)."""
    f = np.zeros(out.steps.shape[0])
    completed = out.status == REACHED_GOAL
    for i in range(n_phases):
        reached = (out.phase > i) | ((out.phase == i) & completed)
        current = (out.phase == i) & ~completed
        d_i = waypoint_dist[:, i]
        grad = np.clip((d_i - np.nan_to_num(out.phase_min_dist[:, i], nan=np.inf)) / d_i, 0.0, 1.0)
        f += np.where(reached, bonus[i] + 1.0, np.where(current, grad, 0.0))
    return f


def f_two_rooms(out: Outcomes, goal_dist: np.ndarray, max_steps: int) -> np.ndarray:
    """Paper §7.1: 1 + 10 (C - c) / C when the objective was achieved, else (D - d) / D with D the distance from
    the start to the target and d the closest the robot came."""
    big_c = float(max_steps)
    done = 1.0 + 10.0 * (big_c - out.steps) / big_c
    return np.where(out.status == REACHED_GOAL, done, (goal_dist - out.min_dist) / goal_dist)
