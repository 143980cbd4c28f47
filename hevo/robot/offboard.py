"""The off-board runner (paper §4): a trained tree driving an e-puck over its serial link, one cycle per 100 ms.

Every cycle: read the calibrated proximity and ambient values, convert them to the network inputs the
simulator produced (hevo/controller/robot_io.py: the inverted IR table, the flash detectors — the conversion the
on-board code uses too), step the tree, send the wheel speeds in steps/s.  Each cycle is one JSON line in the log
(docs/offboard.md).  The motors are stopped on every way out: the end of the run, an error, a failed link,
and SIGINT, SIGTERM or SIGHUP (a closed terminal, a killed job), which end the run as `Stopped`.  A failed
link is reopened with backoff a few times before the runner gives up; a run whose link failed and did not
come back by its end raises LinkLost, so that it never looks like a clean run.
"""

from __future__ import annotations

import contextlib
import json
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hevo.controller.fixed import ONE, steps_per_s
from hevo.controller.program import Controller, Program
from hevo.controller.robot_io import FlashDetector, ir_input, ir_inverse
from hevo.epuck import AMBIENT_INDEX, IR_INDEX
from hevo.robot.protocol import Link, ProtocolError
from hevo.sim.tables import IRTable
from hevo.sim.world import SENSORS

RETRIES = 4
BACKOFF_S = 0.25


class LinkLost(RuntimeError):
    pass


class Stopped(RuntimeError):
    """A signal ended the run (after the motors were stopped)."""

    def __init__(self, signum: int):
        super().__init__(f"stopped by {signal.Signals(signum).name}")
        self.signum = signum


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


@contextlib.contextmanager
def stop_on_signals():
    """SIGINT, SIGTERM and SIGHUP raise Stopped in the main thread, once: a second signal while the motors are
    being stopped is ignored, so it cannot cut the stop short.  Elsewhere than in the main thread (where Python
    cannot set handlers) this does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired = []

    def handler(signum, _frame):
        if not fired:
            fired.append(signum)
            raise Stopped(signum)

    old = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@dataclass
class Summary:
    cycles: int
    overruns: int
    reconnects: int
    period_ms_p99_jitter: float
    ended: str | None = None  # what ended the episode before --duration did (the virtual e-puck's outcome)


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
    ended: Callable[[], str | None] = lambda: None,
    ir_table: IRTable | None = None,
) -> Summary:
    """`ended` is asked every cycle whether the episode is over (the virtual e-puck's outcome file): when it
    says how, the run stops there, motors off, as a clean end."""
    with stop_on_signals():
        return _run(program, connect, duration_s, period_s, log, near, jbot_compat, ended, ir_table)


def _run(program, connect, duration_s, period_s, log, near, jbot_compat, ended, ir_table) -> Summary:
    ctrl = Controller(program, jbot_compat=jbot_compat)
    ctrl.step(np.zeros(len(SENSORS)))  # compiled (or read from the cache) now, not in the link's first cycle
    ctrl.reset()
    inv = ir_inverse(ir_table)  # the readings converted through the table the tree was evolved with
    flashes = (FlashDetector(), FlashDetector())
    logf = open(log, "w", buffering=1) if log else None  # noqa: SIM115 - line-buffered: a kill keeps every cycle
    try:
        link = connect()
    except BaseException:
        if logf:
            logf.close()
        raise
    speeds = (0, 0)
    cycles = overruns = reconnects = failures = 0
    periods: list[float] = []
    t_start = time.monotonic()
    next_t = t_start
    last = None
    lost: ProtocolError | None = None  # the link's failure that no reconnection has mended yet
    how = None
    try:
        while time.monotonic() - t_start < duration_s and (how := ended()) is None:
            try:
                t_link = time.monotonic()
                r = link.cycle(*speeds)
                link_ms = (time.monotonic() - t_link) * 1000
                failures, lost = 0, None
            except ProtocolError as exc:
                link.stop()
                failures, lost = failures + 1, exc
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
        with contextlib.suppress(OSError):
            link.ser.close()
        if logf:
            logf.close()
    if lost is not None:
        raise LinkLost(f"link lost ({lost}) and not back when the run ended after {duration_s:g} s")
    jitter = float(np.percentile(np.abs(np.array(periods) - period_s) * 1000, 99)) if periods else 0.0
    return Summary(cycles, overruns, reconnects, round(jitter, 3), how)


def outcome_file(path: Path) -> Callable[[], str | None]:
    """`ended` for `run`: the status in the virtual e-puck's outcome file, once it has written it."""

    def ended() -> str | None:
        try:
            return str(json.loads(path.read_text())["status"])
        except (OSError, ValueError, KeyError, TypeError):
            return None

    return ended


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
