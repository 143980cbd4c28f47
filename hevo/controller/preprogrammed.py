"""Preprogrammed behaviour primitives (paper §6): hand-written control, the same in simulation and on the robot.

Each behaviour is data, not code: a *linear reflex* of its inputs (wheel = clamp(bias + weights . inputs), in
the wheel-command space [0, 1] where 0.5 stops a wheel), a *timed script* of wheel commands that locks
control until it ends, or JBotEvolver's *corridor steering* (full speed, one wheel slowed by the lateral
readings).  `hevo.controller.program` steps every kind, and the generated C steps the same tables, so the rule
"the same preprogrammed behaviours in simulation and on the real robot" holds by construction.

`style: jbotevolver` (the default) are the behaviours of the paper's own runs (JBotEvolver's
behaviors/TurnLeftBehavior, TurnRightBehavior, MoveForwardBehavior, which solve_maze_preprogrammed.conf
composes with `lock=1`; docs/controller.md):

- Turn Left / Turn Right rotate in place at 0.01 m/s per wheel until the heading has turned pi/2 - 0.05, then
  stop for one cycle, which releases the lock.  JBotEvolver closes that loop on the robot's heading, and drives
  a behaviour's wheels directly, without the actuator's noise, so its turn always lasts the same cycles: 41
  turning (0.1 s x 2 x 0.01 / 0.053 m = 0.0377 rad a cycle) and the stop.  hevo scripts those cycles; on the
  robot the stepper motors make the script the closed loop's turn (docs/simulator.md lists the difference
  that the simulator's 5 % wheel noise makes).
- Follow Wall drives at 0.1 m/s and slows one wheel by 7.5 % to keep its distance to the nearer lateral wall
  (`hevo.controller.program.steer`).

`style: hevo-0.1` are this project's first behaviours, tuned for the paper's 0.3 m-cell mazes: Follow Wall
keeps the robot centred between the lateral walls and slows it near a wall ahead; a 90 degree turn rotates in
place for 8 control cycles at 0.052 m/s per wheel (8 x 0.1 s x 2 x 0.052 / 0.053 m = pi/2) and then drives 3
cycles forward into the new corridor.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from hevo.controller.program import KIND_PREPROGRAMMED, PP_LINEAR, PP_OFFLINE, PP_SCRIPT, PP_STEER, Node
from hevo.sim.world import AXLE, DT, MAX_SPEED, SENSORS

WALL_SENSORS = ["ir_front_right", "ir_right", "ir_left", "ir_front_left"]
JBOT_TURN_RAD = np.pi / 2 - 0.05  # TurnLeftBehavior: the turn ends once the heading has changed this much


def _command(speed: float) -> float:
    """The wheel command in [0, 1] for a wheel speed in m/s (0.5 stops the wheel)."""
    return 0.5 + speed / (2 * MAX_SPEED)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class FollowWall(_Strict):
    """JBotEvolver's MoveForwardBehavior: both wheels at `wheel_speed`, one slowed by `steer` (a fraction) to
    keep the distance to the nearer lateral wall, or to turn away from one read above `near`; setting the
    wheels itself (`direct`), its speed drawn once per sample as wheel_speed x (1 + N(0, wheel noise))."""

    behaviour: Literal["follow-wall"] = "follow-wall"
    style: Literal["jbotevolver", "hevo-0.1"] = "jbotevolver"  # hevo-0.1 is the class below
    wheel_speed: float = Field(0.1, gt=0.0, le=MAX_SPEED)  # m/s
    steer: float = Field(0.075, ge=0.0, le=1.0)
    near: float = Field(0.8, ge=0.0, le=1.0)

    def node(self, name: str) -> Node:
        cmd = [_command(self.wheel_speed), _command(self.wheel_speed * (1 - self.steer)), self.near]
        inputs = [SENSORS.index("ir_right"), SENSORS.index("ir_left")]
        return Node(name, KIND_PREPROGRAMMED, inputs, params=np.array(cmd), pp=PP_STEER, direct=True)


class FollowWallReflex(_Strict):
    """hevo 0.1's: forward at `speed`, steering away from the nearer lateral wall and slowing for a wall ahead."""

    behaviour: Literal["follow-wall"] = "follow-wall"
    style: Literal["jbotevolver", "hevo-0.1"]  # always hevo-0.1 here (behaviour_from)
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


def _turn_script(
    name: str, behaviour: str, d: float, cycles: int, after: list[tuple[float, float, int]], direct: bool = False
) -> Node:
    """A locking script: `cycles` in place at wheel commands 0.5 -+ `d` (turn-left: left wheel back), then
    the (left, right, cycles) segments `after`."""
    sign = 1.0 if behaviour == "turn-left" else -1.0
    segs = [(0.5 - sign * d, 0.5 + sign * d, cycles), *after]
    params = np.array([len(segs), *[v for seg in segs for v in seg]], dtype=np.float64)
    return Node(name, KIND_PREPROGRAMMED, [], params=params, pp=PP_SCRIPT, locking=True, direct=direct)


def _turn_command(steps: int, degrees: float) -> float:
    """Wheel-command offset from 0.5 that rotates the robot in place by `degrees` in `steps` cycles."""
    omega = np.radians(degrees) / (steps * DT)
    v = omega * AXLE / 2
    return v / (2 * MAX_SPEED)


class Turn(_Strict):
    """JBotEvolver's TurnLeftBehavior / TurnRightBehavior: in place at `wheel_speed` until the heading has turned
    `degrees`, then one cycle stopped, which releases the lock; locking; setting the wheels itself (`direct`)."""

    behaviour: Literal["turn-left", "turn-right"]
    style: Literal["jbotevolver", "hevo-0.1"] = "jbotevolver"  # hevo-0.1 is the class below
    wheel_speed: float = Field(0.01, gt=0.0, le=MAX_SPEED)  # m/s
    degrees: float = Field(float(np.degrees(JBOT_TURN_RAD)), gt=0.0, le=360.0)

    def turn_cycles(self) -> int:
        """The cycles before the heading has turned `degrees`: JBotEvolver checks the angle turned before each
        cycle's move and stops at the first cycle that finds it reached."""
        per_cycle = DT * 2 * self.wheel_speed / AXLE
        return int(np.ceil(np.radians(self.degrees) / per_cycle - 1e-9))

    def node(self, name: str) -> Node:
        d = _command(self.wheel_speed) - 0.5
        return _turn_script(name, self.behaviour, d, self.turn_cycles(), [(0.5, 0.5, 1)], direct=True)


class TimedTurn(_Strict):
    """hevo 0.1's: rotate in place by `degrees` over `turn_steps` cycles, then drive `forward_steps` cycles;
    locking."""

    behaviour: Literal["turn-left", "turn-right"]
    style: Literal["jbotevolver", "hevo-0.1"]  # always hevo-0.1 here (behaviour_from)
    degrees: float = Field(90.0, gt=0.0, le=360.0)
    turn_steps: int = Field(8, ge=1)
    forward_steps: int = Field(3, ge=0)
    forward_speed: float = Field(0.9, ge=0.0, le=1.0)

    def node(self, name: str) -> Node:
        d = _turn_command(self.turn_steps, self.degrees)
        if d > 0.5:
            raise ValueError(f"{self.degrees} degrees in {self.turn_steps} cycles exceeds the wheel speed cap")
        after = [(self.forward_speed, self.forward_speed, self.forward_steps)] if self.forward_steps else []
        return _turn_script(name, self.behaviour, d, self.turn_steps, after)


class PushButton(_Strict):
    """An *offline* behaviour (paper §7): on the robot a hardware hook (camera search, align, push); in
    simulation, as JBotEvolver's OpenDoorBehavior and TwoRoomsEnvironment.openDoor: the robot stops at once
    (`direct`), the doors open if they are closed and the robot is within `reach` of a button, on its room's
    side of it, and they then stay open the task's `door_open` cycles.  Every press advances the sample's clock
    by the behaviour's time on the real robot, `duration` cycles, or `duration_near_wall` when a lateral IR
    sensor reads (JBotEvolver's post-evaluation figures, the paper's "average amount of time")."""

    behaviour: Literal["push-button"] = "push-button"
    style: Literal["jbotevolver", "hevo-0.1"] = "jbotevolver"  # hevo-0.1 is the class below
    duration: int = Field(284, ge=1)  # cycles: 28.4 s
    duration_near_wall: int = Field(325, ge=1)
    reach: float = Field(0.2, gt=0.0)  # m

    def node(self, name: str) -> Node:
        params = np.array([self.duration, self.reach, self.duration_near_wall], float)
        return Node(name, KIND_PREPROGRAMMED, [], params=params, pp=PP_OFFLINE, direct=True)


class RearmingPushButton(_Strict):
    """hevo 0.1's: the robot stands still from the next cycle, the doors open (or their timer restarts) if it
    is within `reach` of a button, and the clock advances by `duration` cycles, the doors' time with it."""

    behaviour: Literal["push-button"] = "push-button"
    style: Literal["jbotevolver", "hevo-0.1"]  # always hevo-0.1 here (behaviour_from)
    duration: int = Field(100, ge=1)  # cycles: 10 s
    reach: float = Field(0.2, gt=0.0)  # m

    def node(self, name: str) -> Node:
        return Node(name, KIND_PREPROGRAMMED, [], params=np.array([self.duration, self.reach], float), pp=PP_OFFLINE)


Behaviour = FollowWall | FollowWallReflex | MoveForward | Turn | TimedTurn | PushButton | RearmingPushButton
BEHAVIOURS = ("follow-wall", "move-forward", "turn-left", "turn-right", "push-button")
STYLES = ("jbotevolver", "hevo-0.1")


def behaviour_from(options: dict) -> Behaviour:
    """Validate a preprogrammed node's options (`behaviour:` picks the kind, `style:` JBotEvolver's or hevo
    0.1's where there are both); raises pydantic's ValidationError."""
    kind = options.get("behaviour")
    old = options.get("style") == "hevo-0.1"
    cls = {
        "follow-wall": FollowWallReflex if old else FollowWall,
        "move-forward": MoveForward,
        "push-button": RearmingPushButton if old else PushButton,
    }.get(kind, TimedTurn if old else Turn)
    return cls.model_validate(options)
