"""A virtual e-puck behind a real pseudo-terminal: the firmware's serial protocols (e-puck1 advanced sercom in
ASCII and binary, e-puck2 sercom v2) answered by one robot in a pymunk world (rigid-body contacts: a second
physics next to the batched simulator's push-out).

The arena is one sample of a hevo task (the same walls, lights, start pose, region labels and sensor personality as
the batched simulator); the IR sensors are the batched simulator's own (hevo.sim.sensors: the same ray casts
against the same rectangles, the same tables, noise and gain) read at the pymunk body's pose, reported as the
calibrated raw value that the avg row maps back to that reading.  Ambient light: 3950 +- noise, 400 lower per unit
of what the batched simulator's light sensor reads (hevo.sim.light, under the task's rules), which also raises
the lateral IR readings as in the simulator.  The near-robot sensor and the end of an episode (collision, goal,
phases, wrong way) are the simulator's too (hevo.sim.sensors.near_robot, hevo.sim.rules).  Each speed command
advances the world one control cycle (100 ms, in 10 sub-steps).  Without a command for 1 s the motors stop (a
watchdog, so a lost link leaves the robot still).  A reply is held back for the time its request and its bytes
take on a serial line at the configured baud rate (10 bits a byte; 115200 by default, the e-puck's Bluetooth
link), so a runner meets the robot's timing, not a pseudo-terminal's.
"""

from __future__ import annotations

import json
import math
import os
import select
import time
import tty
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pymunk

from hevo.epuck import IR_DEG, IR_INDEX, STEP_M
from hevo.evaluate import keyed
from hevo.sim.light import draw_light_rows, light_sensors, new_light_state
from hevo.sim.params import SimParams
from hevo.sim.rules import RUNNING, region, sample_rules
from hevo.sim.sensors import ir_at_pose, near_robot
from hevo.sim.tables import IRTable, default_ir_table, default_light_table
from hevo.sim.world import AXLE, COLLIDED, DT, REACHED_GOAL, ROBOT_RADIUS, SENSORS, WRONG_WAY, SampleBatch
from hevo.tasks import TASKS

AMBIENT_DARK = 3950
AMBIENT_PER_FLASH = 400
STATUS = {COLLIDED: "collided", REACHED_GOAL: "solved", WRONG_WAY: "wrong-way"}
WATCHDOG_S = 1.0
REOPEN_WAIT_S = 3.0  # how long a closed line may stay closed before the runner counts as gone


@dataclass
class Outcome:
    cycles: int = 0
    status: str = "running"  # running, solved, wrong-way, collided
    phase: int = 0  # the phase it ended in (a task in phases: the rescue's room 0, maze 1, return 2)
    collisions: int = 0
    final_dist: float = 0.0
    speeds: tuple[int, int] = (0, 0)
    events: list[str] = field(default_factory=list)


class VirtualEpuck:
    """One robot in sample `index` of a batch (the batched simulator's arena), in pymunk."""

    def __init__(
        self, batch: SampleBatch, index: int, params: SimParams, seed: int = 0, ir_table: IRTable | None = None
    ):
        self.batch = b = _one(batch, index)
        self.params = params
        self.rng = np.random.default_rng(seed)
        self.rects = np.ascontiguousarray(b.rects[b.rect_start[0] : b.rect_start[1]])
        # the kernel's four sensors (IR_INDEX) first, then the other four with the row of the one they mirror
        self._ir_order = list(IR_INDEX) + [k for k in range(8) if k not in IR_INDEX]
        self._ir_angles = np.array([IR_DEG[k] for k in self._ir_order])
        mirror = [IR_INDEX.index(k) if k in IR_INDEX else k % 4 for k in self._ir_order]
        self._ir_rows = np.array([b.ir_rows[0, m] for m in mirror], dtype=np.int64)
        self._ir_offsets = np.array([b.ir_offsets[0, m] for m in mirror], dtype=np.float64)
        self.table = ir_table if ir_table is not None else default_ir_table()
        self.space = pymunk.Space()
        for x0, y0, x1, y1 in b.rects[b.rect_start[0] : b.rect_start[1]]:
            box = pymunk.Poly(self.space.static_body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
            box.friction = 0.0
            self.space.add(box)
        self.body = pymunk.Body(0.15, pymunk.moment_for_circle(0.15, 0, ROBOT_RADIUS))
        self.body.position = (float(b.start[0, 0]), float(b.start[0, 1]))
        self.body.angle = float(b.start[0, 2])
        self.shape = pymunk.Circle(self.body, ROBOT_RADIUS)
        self.shape.friction = 0.0
        self.space.add(self.body, self.shape)
        self.shape.filter = pymunk.ShapeFilter(categories=1)
        # the wheels drag the body through joints of bounded force from a kinematic control body (pymunk's
        # top-down pattern): setting the body's velocity directly would override the contacts and let the
        # robot drive through walls
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        pivot.max_bias, pivot.max_force = 0.0, 5.0  # N: 0.1 m/s within a sub-step
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.error_bias, gear.max_bias, gear.max_force = 0.0, 0.0, 0.2  # N m
        self.space.add(self.control, pivot, gear)
        self.speeds = (0, 0)  # steps/s commanded
        self.out = Outcome()
        self.lights = np.ascontiguousarray(b.lights[b.light_start[0] : b.light_start[1]])
        self.light_table = default_light_table()
        self.lamps, self.eyes = new_light_state(len(self.lights))
        self.last_cmd = time.monotonic()
        # a task in phases (the rescue): region layer and waypoint per phase; the teammate, once found, trails
        self.n_phases = int(b.n_phases[0])
        self.goal = b.waypoints[0, 0]  # the goal itself in a single-phase task
        self.teammate = b.teammate[0].astype(float).copy()
        self.near_seen = self.near_lost = False
        self.near_now = False
        self.near_cycle = -1  # the cycle near() last sensed in
        self.trail = np.zeros((params.teammate_lag + 1, 2))  # the robot's positions, as the kernel keeps them
        # the sensor noise's generator: hevo.sim.rng's state, as the kernel's episodes draw from; the light
        # sensors' table rows are its first draws, as in the kernel
        self.ir_rng = np.random.SeedSequence(seed).generate_state(1, np.uint64)
        if params.jbot_sensors:
            draw_light_rows(self.ir_rng, self.light_table.ref.shape[0], self.eyes)
        self.sensed_cycle = -1  # the cycle sense() last ran in
        self.ir_now = np.zeros(8)
        self.light_now = np.zeros(2)

    @classmethod
    def for_task(
        cls, task: str, seed: int = 0, config: int = 0, rules: str = "jbotevolver", ir_table: IRTable | None = None
    ) -> VirtualEpuck:
        t = TASKS[task](TASKS[task].Opts(rules=rules), ir_table=ir_table)
        batch = t.samples([keyed(seed, 7, config)], [config % t.n_configs])
        return cls(batch, 0, t.sim_params(), seed, ir_table=t.ir_table)

    # ---- physics
    def step(self, left: int, right: int) -> None:
        """One control cycle with these wheel speeds (steps/s): 100 ms in 10 sub-steps."""
        if self.near_cycle != self.out.cycles:  # served over the line, nobody read it: the world still needs it
            self.near()
        self.speeds = (int(left), int(right))
        self.last_cmd = time.monotonic()
        noise = self.params.wheel_noise
        vl = left * STEP_M * (1 + noise * self.rng.standard_normal())
        vr = right * STEP_M * (1 + noise * self.rng.standard_normal())
        hit = False
        for _ in range(10):
            th = self.body.angle
            v = 0.5 * (vl + vr)
            self.control.angle = th
            self.control.velocity = (v * math.cos(th), v * math.sin(th))
            self.control.angular_velocity = (vr - vl) / AXLE
            self.space.step(DT / 10)
            hit = hit or bool(self.space.shape_query(self.shape))
        if self.params.teammate_lag > 0:
            self.trail[self.out.cycles % len(self.trail)] = tuple(self.body.position)
        self.out.cycles += 1
        if hit:
            self.out.collisions += 1
        self._update_outcome(hit)

    def _update_outcome(self, hit: bool) -> None:
        """The kernel's end-of-cycle rules (hevo.sim.rules.sample_rules) at the body's pose."""
        if self.out.status != "running":
            return
        b = self.batch
        x, y = (float(v) for v in self.body.position)
        layer = self.out.phase * int(b.region_shape[0, 0] * b.region_shape[0, 1])
        lab = region(b.region_geom, b.region_shape, b.region_outside, b.region_start, b.region_labels, 0, x, y, layer)
        d = math.hypot(x - self.goal[0], y - self.goal[1])
        at_goal = bool(b.goal_radius[0] > 0.0 and d - ROBOT_RADIUS <= b.goal_radius[0])
        status, phase = sample_rules(
            hit, self.params.end_on_collision, at_goal, lab, self.near_now, self.out.phase, self.n_phases,
            int(b.phase_on_near[0]),
        )  # fmt: skip
        if status != RUNNING:
            self.out.status = STATUS[status]
        elif phase != self.out.phase:
            self.out.phase = phase
            self.goal = b.waypoints[0, phase]
        self.out.final_dist = float(math.hypot(x - self.goal[0], y - self.goal[1]))

    def warm(self) -> None:
        """Load (or compile) the simulator's compiled sensors and rules now, not within a request's time: this
        cycle's readings, and the rules on throwaway state."""
        self.sense()
        b = self.batch
        region(b.region_geom, b.region_shape, b.region_outside, b.region_start, b.region_labels, 0, 0.0, 0.0, 0)
        sample_rules(False, False, False, 0, False, 0, 1, -1)
        near_robot(0, 0.0, 0.0, 0.0, 0.0, False, False, self.trail.copy(), 0, 0.0)

    def watchdog(self) -> None:
        if self.speeds != (0, 0) and time.monotonic() - self.last_cmd > WATCHDOG_S:
            self.speeds = (0, 0)
            self.out.events.append("watchdog: motors stopped")

    # ---- sensors
    def ir_inputs(self) -> np.ndarray:
        """What each of the 8 IR sensors reads at the body's pose, as a network input: the batched simulator's
        sensor model (hevo.sim.sensors), the kernel's four sensors first so that, from the same generator state,
        they meet the kernel's noise draws.  Without the light's boost (`sense` adds it)."""
        x, y = self.body.position
        vals = ir_at_pose(
            float(x), float(y), float(self.body.angle), self.rects, self._ir_angles, self._ir_rows,
            self._ir_offsets, self.table.distances_cm, self.table.row_coef, self.table.avg_coef,
            self.params.to_array(), self.ir_rng,
        )  # fmt: skip
        out = np.empty(8)
        out[self._ir_order] = vals
        return out

    def sense(self) -> None:
        """This cycle's IR and light readings, once per cycle as the kernel senses: the IR at the body's pose,
        then the light sensors (hevo.sim.light), which raise the lateral IR readings when they see a light."""
        if self.sensed_cycle == self.out.cycles:
            return
        self.sensed_cycle = self.out.cycles
        ir = self.ir_inputs()
        kernel_ir = ir[list(IR_INDEX)]  # the kernel's four, whose lateral two the light boosts
        sv = np.zeros(len(SENSORS))
        x, y = (float(v) for v in self.body.position)
        th = float(self.body.angle)
        p, lt = self.params, self.light_table
        light_sensors(
            self.lamps, self.eyes, self.out.cycles, x, y, th, math.cos(th), math.sin(th), self.lights, 0,
            len(self.lights), kernel_ir, sv, self.ir_rng, p.to_array(), lt.distances_cm, lt.ref, lt.std,
            math.cos(math.radians(p.light_cone_deg)), p.jbot_sensors,
        )  # fmt: skip
        ir[list(IR_INDEX)] = kernel_ir
        self.ir_now = ir
        self.light_now = sv[4:6].copy()

    def prox(self) -> list[int]:
        """The 8 calibrated raw values the robot reports: the avg row at the distance each reading stands for."""
        self.sense()
        t = self.table
        out = []
        for v in self.ir_now:
            d = t.distances_cm[-1] * (1 - v)
            floor = int(self.rng.integers(0, 6)) if self.params.ir_noise else 0  # what a robot reads of nothing
            out.append(int(round(np.interp(d, t.distances_cm, t.avg))) if v > 0 else floor)
        return out

    def near(self) -> bool:
        """The near-robot sensor (hevo.sim.sensors.near_robot, the kernel's): the teammate's centre within range;
        once seen and lost, off; once found, the teammate follows `teammate_lag` cycles behind.

        The e-puck has no such sensor (the paper pressed a key); the transfer check reads it from here."""
        self.near_cycle = self.out.cycles
        x, y = (float(v) for v in self.body.position)
        near, tx, ty, self.near_seen, self.near_lost = near_robot(
            self.out.cycles, x, y, float(self.teammate[0]), float(self.teammate[1]), self.near_seen, self.near_lost,
            self.trail, self.params.teammate_lag, self.params.near_range,
        )  # fmt: skip
        self.teammate[:] = (tx, ty)
        self.near_now = near > 0.0
        return self.near_now

    def ambient(self) -> list[int]:
        """The 8 ambient readings (higher = darker): dark, less by AMBIENT_PER_FLASH per unit of what the light
        sensor on each side reads (left: IR5, right: IR2)."""
        self.sense()
        amb = [AMBIENT_DARK + int(self.rng.integers(-5, 6)) for _ in range(8)]
        amb[5] -= int(AMBIENT_PER_FLASH * self.light_now[0])
        amb[2] -= int(AMBIENT_PER_FLASH * self.light_now[1])
        return amb


def _one(batch: SampleBatch, s: int) -> SampleBatch:
    """Sample `s` of a batch as a batch of one (the arrays the robot reads)."""
    r0, r1 = batch.rect_start[s], batch.rect_start[s + 1]
    l0, l1 = batch.light_start[s], batch.light_start[s + 1]
    nx, ny = batch.region_shape[s]
    g0 = batch.region_start[s]
    one = {f: getattr(batch, f)[s : s + 1] for f in ("start", "goal", "goal_dist", "region_geom", "region_shape",
           "region_outside", "ir_rows", "ir_offsets", "cell", "path")}  # fmt: skip
    return SampleBatch(
        rects=batch.rects[r0:r1], rect_start=np.array([0, r1 - r0]), lights=batch.lights[l0:l1],
        light_start=np.array([0, l1 - l0]), region_start=np.array([0]),
        region_labels=batch.region_labels[g0 : g0 + nx * ny * batch.n_phases[s]], teammate=batch.teammate[s : s + 1],
        seeds=batch.seeds[s : s + 1], cfg=batch.cfg[s : s + 1], n_phases=batch.n_phases[s : s + 1],
        waypoints=batch.waypoints[s : s + 1], waypoint_dist=batch.waypoint_dist[s : s + 1],
        phase_on_near=batch.phase_on_near[s : s + 1], rect_door=batch.rect_door[r0:r1], areas=batch.areas[s : s + 1],
        dust_events=batch.dust_events[s : s + 1], buttons=batch.buttons[s : s + 1],
        goal_radius=batch.goal_radius[s : s + 1], goal_on_doors=batch.goal_on_doors[s : s + 1], **one,
    )  # fmt: skip


class Server:
    """The firmware's side of the serial line, on the master end of a pseudo-terminal."""

    def __init__(self, robot: VirtualEpuck, protocol: str, drop_after: int | None = None, delay_ms: float = 0,
                 corrupt_every: int | None = None, baud: int | None = 115200, outcome: Path | None = None):  # fmt: skip
        self.robot, self.protocol = robot, protocol
        self.outcome = outcome  # written (atomically) when the episode ends: how a runner learns that it did
        self.drop_after, self.delay, self.corrupt_every = drop_after, delay_ms / 1000, corrupt_every
        self.byte_s = 10 / baud if baud else 0.0  # start bit, 8 data bits, stop bit
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.path = os.ttyname(self.slave)
        self.replies = 0
        self.received = 0  # request bytes since the last reply
        robot.warm()  # load the compiled sensor and rule models before the first request

    def _send(self, data: bytes) -> None:
        """Reply `data` once it and the request bytes before it would have crossed the serial line."""
        wait = self.delay + (self.received + len(data)) * self.byte_s
        self.received = 0
        if wait:
            time.sleep(wait)
        self.replies += 1
        if self.corrupt_every and self.replies % self.corrupt_every == 0 and data:
            data = bytes([data[0] ^ 0x5A]) + data[1:]
        os.write(self.master, data)

    def serve(self) -> Outcome:
        os.write(self.master, b"\r\nWELCOME to the virtual e-puck (hevo)\r\n")
        buf = b""
        opened = False
        closed_since = None
        while True:
            ready, _, _ = select.select([self.master], [], [], 0.1)
            self.robot.watchdog()
            if not ready:
                continue
            try:
                chunk = os.read(self.master, 512)
                closed_since = None
            except OSError:  # the runner closed its end: gone, unless it reopens it soon (a reconnection)
                closed_since = closed_since or time.monotonic()
                if time.monotonic() - closed_since > REOPEN_WAIT_S:
                    break
                time.sleep(0.05)
                continue
            if not opened:
                os.close(self.slave)  # from now on, EOF means the runner is gone
                opened = True
            buf += chunk
            self.received += len(chunk)
            buf = self._handle(buf)
            if self.outcome is not None and self.robot.out.status != "running" and not self.outcome.exists():
                tmp = self.outcome.with_name(f".{self.outcome.name}.tmp")
                tmp.write_text(json.dumps(asdict(self.robot.out)) + "\n")
                tmp.replace(self.outcome)
            if self.drop_after is not None and self.robot.out.cycles >= self.drop_after:
                self.robot.speeds = (0, 0)
                self.robot.out.events.append(f"link dropped after {self.robot.out.cycles} cycles; motors stopped")
                break
        os.close(self.master)
        self.robot.out.speeds = self.robot.speeds
        return self.robot.out

    def _handle(self, buf: bytes) -> bytes:
        r = self.robot
        while buf:
            if buf[0] == 0xF7:  # e-puck2: set actuators (19 bytes follow)
                if len(buf) < 20:
                    return buf
                left, right = np.frombuffer(buf[2:6], "<i2")
                r.step(int(left), int(right))
                buf = buf[20:]
                continue
            if buf[0] == 0xF8:  # e-puck2: all sensors, 103 bytes
                pkt = bytearray(103)
                pkt[37:53] = np.array(r.prox(), "<i2").tobytes()
                pkt[53:69] = np.array(r.ambient(), "<i2").tobytes()
                self._send(bytes(pkt))
                buf = buf[1:]
                continue
            if buf[0] >= 0x80:  # binary: negated commands up to a 0x00
                end = _binary_end(buf)
                if end < 0:
                    return buf
                pkt, buf = buf[:end], buf[end + 1 :]
                reply, i = b"", 0
                while i < len(pkt):
                    c = (-pkt[i]) & 0xFF
                    if c == ord("D"):
                        left, right = np.frombuffer(pkt[i + 1 : i + 5], "<i2")
                        r.step(int(left), int(right))
                        i += 5
                        continue
                    if c == ord("N"):
                        reply += np.array(r.prox(), "<i2").tobytes()
                    elif c == ord("O"):
                        reply += np.array(r.ambient(), "<i2").tobytes()
                    i += 1
                if reply:
                    self._send(reply)
                continue
            if b"\n" not in buf and b"\r" not in buf:
                return buf
            cut = min(k for k in (buf.find(b"\r"), buf.find(b"\n")) if k >= 0)
            line, buf = buf[:cut].decode("ascii", "replace").strip(), buf[cut + 1 :]
            if not line:
                continue
            cmd, *args = line.split(",")
            if cmd == "D" and len(args) == 2:
                r.step(int(args[0]), int(args[1]))
                self._send(b"d\r\n")
            elif cmd == "N":
                self._send(("n," + ",".join(map(str, r.prox())) + "\r\n").encode())
            elif cmd == "O":
                self._send(("o," + ",".join(map(str, r.ambient())) + "\r\n").encode())
            elif cmd == "S":
                r.speeds = (0, 0)
                self._send(b"s\r\n")
            else:
                self._send(b"z,Command not found\r\n")
        return buf


def _binary_end(buf: bytes) -> int:
    """Index of the 0x00 that ends the binary packet at the start of `buf` (skipping D's 4 argument bytes)."""
    i = 0
    while i < len(buf):
        if buf[i] == 0:
            return i
        i += 5 if ((-buf[i]) & 0xFF) == ord("D") else 1
    return -1
