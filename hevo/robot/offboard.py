"""The off-board runner (paper §4): a trained tree driving an e-puck over its serial link, one cycle per 100 ms.

Every cycle: read the calibrated proximity and ambient values, convert them to the network inputs the
simulator produced (codegen.inputs: the inverted IR table, the flash detectors — the conversion the on-board
code uses too), step the tree, send the wheel speeds in steps/s.  Each cycle is one JSON line in the log
(docs/offboard.md).  The motors are stopped on exit, on Ctrl-C, on an error, and whenever the link fails; a
failed link is reopened with backoff a few times before the runner gives up with a clear message.
"""

from __future__ import annotations

import contextlib
import json
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from codegen.fixed import ONE, steps_per_s
from codegen.inputs import FlashDetector, ir_input, ir_inverse
from hevo.program import Controller, Program
from hevo.robot.protocol import Link, ProtocolError
from hevo.sim.world import SENSORS

IR_INDEX = (0, 2, 5, 7)  # hevo's IR inputs (front right, right, left, front left) among the robot's IR0..IR7
AMBIENT_INDEX = (5, 2)  # light_left <- IR5, light_right <- IR2
RETRIES = 4
BACKOFF_S = 0.25


class LinkLost(RuntimeError):
    pass


@dataclass
class Summary:
    cycles: int
    overruns: int
    reconnects: int
    period_ms_p99_jitter: float


class NearKey:
    """The near-robot input toggled from the keyboard (Enter), as the paper's real-robot rescue did."""

    def __init__(self) -> None:
        self.on = False
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        import sys

        for _ in sys.stdin:
            self.on = not self.on

    def __call__(self) -> bool:
        return self.on


def run(
    program: Program,
    connect: Callable[[], Link],
    *,
    duration_s: float,
    period_s: float = 0.1,
    log: Path | None = None,
    near: Callable[[], bool] = lambda: False,
    jbot_compat: bool = True,
) -> Summary:
    ctrl = Controller(program, jbot_compat=jbot_compat)
    inv = ir_inverse()
    flashes = (FlashDetector(), FlashDetector())
    link = connect()
    speeds = (0, 0)
    cycles = overruns = reconnects = failures = 0
    periods: list[float] = []
    logf = open(log, "w") if log else None  # noqa: SIM115 - closed in finally
    t_start = time.monotonic()
    next_t = t_start
    last = None
    try:
        while time.monotonic() - t_start < duration_s:
            try:
                t_link = time.monotonic()
                r = link.cycle(*speeds)
                link_ms = (time.monotonic() - t_link) * 1000
                failures = 0
            except ProtocolError as exc:
                link.stop()
                failures += 1
                if failures > RETRIES:
                    raise LinkLost(f"link lost ({exc}); {RETRIES} reconnections did not bring it back") from None
                link = _reconnect(connect, link, failures, exc)
                reconnects += 1
                speeds = (0, 0)
                continue
            x = np.zeros(len(SENSORS))
            for k, i in enumerate(IR_INDEX):
                x[k] = ir_input(inv, r.prox[i]) / ONE
            x[4] = flashes[0].step(r.ambient[AMBIENT_INDEX[0]]) / ONE
            x[5] = flashes[1].step(r.ambient[AMBIENT_INDEX[1]]) / ONE
            x[6] = 1.0 if near() else 0.0
            wheels, path = ctrl.step(x)
            speeds = (steps_per_s(round(wheels[0] * ONE)), steps_per_s(round(wheels[1] * ONE)))
            now = t_link  # a cycle's time is when its request (with the last speeds) went out
            if last is not None:
                periods.append(now - last)
            last = now
            cycles += 1
            late = now > next_t + period_s
            overruns += late
            if logf:
                logf.write(json.dumps({
                    "cycle": cycles, "t": round(now - t_start, 4), "prox": list(r.prox), "ambient": list(r.ambient),
                    "inputs": [round(float(v), 5) for v in x], "active": path, "speeds": list(speeds),
                    "link_ms": round(link_ms, 2), "overrun": bool(late),
                }) + "\n")  # fmt: skip
            next_t += period_s
            if late:
                next_t = now
            else:
                time.sleep(max(0.0, next_t - time.monotonic()))
    finally:
        link.stop()
        link.ser.close()
        if logf:
            logf.close()
    jitter = float(np.percentile(np.abs(np.array(periods) - period_s) * 1000, 99)) if periods else 0.0
    return Summary(cycles, overruns, reconnects, round(jitter, 3))


def _reconnect(connect: Callable[[], Link], link: Link, attempt: int, why: Exception) -> Link:
    """Close the broken link and open it again after a backoff that doubles with each failure in a row."""
    with contextlib.suppress(OSError):  # the link is already broken; closing is best effort
        link.ser.close()
    while True:
        time.sleep(BACKOFF_S * 2 ** (attempt - 1))
        try:
            return connect()
        except ProtocolError as exc:
            attempt += 1
            if attempt > RETRIES:
                raise LinkLost(f"link lost ({why}); reopening it failed: {exc}") from None
