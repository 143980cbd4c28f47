"""Preprogrammed behaviour primitives (paper §6): hand-written control, the same in simulation and on the robot.

Each behaviour is data, not code: a *linear reflex* of its inputs (wheel = clamp(bias + weights . inputs), in
the wheel-command space [0, 1] where 0.5 stops a wheel) or a *timed script* of wheel commands that locks
control until it ends.  `hevo.controller.program` steps both kinds, and the generated C steps the same tables, so the
rule "the same preprogrammed behaviours in simulation and on the real robot" holds by construction.

The defaults are tuned for the e-puck in the paper's 0.3 m-cell mazes (0.2 m corridors): Follow Wall keeps the
robot centred between the lateral walls and slows it near a wall ahead; a 90 degree turn rotates in place for
8 control cycles at 0.052 m/s per wheel (8 x 0.1 s x 2 x 0.052 / 0.053 m = pi/2) and then drives 3 cycles
forward into the new corridor.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from hevo.controller.program import KIND_PREPROGRAMMED, PP_LINEAR, PP_OFFLINE, PP_SCRIPT, Node
from hevo.sim.world import AXLE, DT, MAX_SPEED, SENSORS

WALL_SENSORS = ["ir_front_right", "ir_right", "ir_left", "ir_front_left"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class FollowWall(_Strict):
    """Forward at `speed`, steering away from the nearer lateral wall and slowing for a wall ahead."""

    behaviour: Literal["follow-wall"] = "follow-wall"
    speed: float = Field(0.9, ge=0.0, le=1.0)  # wheel command; 0.9 = 0.08 m/s
    centring: float = Field(0.3, ge=0.0)  # per unit of (left - right) lateral reading
    avoid: float = Field(0.6, ge=0.0)  # steer away from a wall seen by one front sensor
    brake: float = Field(0.25, ge=0.0)  # slow down per unit of front reading

    def node(self, name: str) -> Node:
        fr, r, lf, fl = (WALL_SENSORS.index(s) for s in ("ir_front_right", "ir_right", "ir_left", "ir_front_left"))
        wl = np.zeros(4)
        wr = np.zeros(4)
        # a wall on the left (ir_left, ir_front_left) speeds up the left wheel and slows the right one
        wl[lf] += self.centring / 2
        wr[lf] -= self.centring / 2
        wl[r] -= self.centring / 2
        wr[r] += self.centring / 2
        wl[fl] += self.avoid / 2 - self.brake
        wr[fl] -= self.avoid / 2 + self.brake
        wl[fr] -= self.avoid / 2 + self.brake
        wr[fr] += self.avoid / 2 - self.brake
        params = np.concatenate([[self.speed, self.speed], wl, wr])
        return Node(name, KIND_PREPROGRAMMED, [SENSORS.index(s) for s in WALL_SENSORS], params=params, pp=PP_LINEAR)


class MoveForward(_Strict):
    """Both wheels at `speed`, no sensors."""

    behaviour: Literal["move-forward"] = "move-forward"
    speed: float = Field(0.8, ge=0.0, le=1.0)

    def node(self, name: str) -> Node:
        return Node(name, KIND_PREPROGRAMMED, [], params=np.array([self.speed, self.speed]), pp=PP_LINEAR)


def _turn_command(steps: int, degrees: float) -> float:
    """Wheel-command offset from 0.5 that rotates the robot in place by `degrees` in `steps` cycles."""
    omega = np.radians(degrees) / (steps * DT)
    v = omega * AXLE / 2
    return v / (2 * MAX_SPEED)


class Turn(_Strict):
    """Rotate in place by `degrees` over `turn_steps` cycles, then drive `forward_steps` cycles; locking."""

    behaviour: Literal["turn-left", "turn-right"]
    degrees: float = Field(90.0, gt=0.0, le=360.0)
    turn_steps: int = Field(8, ge=1)
    forward_steps: int = Field(3, ge=0)
    forward_speed: float = Field(0.9, ge=0.0, le=1.0)

    def node(self, name: str) -> Node:
        d = _turn_command(self.turn_steps, self.degrees)
        if d > 0.5:
            raise ValueError(f"{self.degrees} degrees in {self.turn_steps} cycles exceeds the wheel speed cap")
        sign = 1.0 if self.behaviour == "turn-left" else -1.0
        segs = [(0.5 - sign * d, 0.5 + sign * d, self.turn_steps)]
        if self.forward_steps:
            segs.append((self.forward_speed, self.forward_speed, self.forward_steps))
        params = np.array([len(segs), *[v for seg in segs for v in seg]], dtype=np.float64)
        return Node(name, KIND_PREPROGRAMMED, [], params=params, pp=PP_SCRIPT, locking=True)


class PushButton(_Strict):
    """An *offline* behaviour (paper §7): on the robot a hardware hook (camera search, align, push); in
    simulation the robot stands still, the doors open if it is within `reach` of a button, and the sample's
    clock advances by `duration` cycles (the behaviour's mean time on the real robot)."""

    behaviour: Literal["push-button"] = "push-button"
    duration: int = Field(100, ge=1)  # cycles: 10 s
    reach: float = Field(0.2, gt=0.0)  # m

    def node(self, name: str) -> Node:
        return Node(name, KIND_PREPROGRAMMED, [], params=np.array([self.duration, self.reach], float), pp=PP_OFFLINE)


Behaviour = FollowWall | MoveForward | Turn | PushButton
BEHAVIOURS = ("follow-wall", "move-forward", "turn-left", "turn-right", "push-button")


def behaviour_from(options: dict) -> Behaviour:
    """Validate a preprogrammed node's options (`behaviour:` picks the kind); raises pydantic's ValidationError."""
    kind = options.get("behaviour")
    cls = {"follow-wall": FollowWall, "move-forward": MoveForward, "push-button": PushButton}.get(kind, Turn)
    return cls.model_validate(options)
