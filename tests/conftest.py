"""Shared helpers: hand-built arenas and controllers whose behaviour can be computed by hand."""

from __future__ import annotations

import os

import numpy as np
import pytest

from hevo.controller.ctrnn import Layout
from hevo.sim.kernel import Outcomes, SimParams, ctrnn_program, simulate
from hevo.sim.world import MAX_PHASES, REGION_NEUTRAL, SampleBuilder

# What `make toolchains` installs; `make test` sets HEVO_REQUIRE_TOOLCHAINS, so a missing one fails the C checks
APT = (
    "apt-get install -y --no-install-recommends gcc make gcc-avr avr-libc simavr gcc-arm-none-eabi qemu-system-arm "
    "chromium chromium-driver"
)


def require(*targets: str) -> None:
    """Skip (or, under `make test`, fail) a test whose cross toolchains or simulators are missing, saying how to
    install them: a C check never passes by being skipped unseen."""
    from hevo.codegen.harness import available

    missing = [t for t in targets if not available(t)]
    if missing:
        msg = f"no {', '.join(missing)} toolchain; install with: {APT}"
        if os.environ.get("HEVO_REQUIRE_TOOLCHAINS"):
            pytest.fail(msg)
        pytest.skip(msg)


def require_browser() -> None:
    """The browser tests need Debian's chromium and chromedriver and selenium; `make toolchains` installs them."""
    import importlib.util
    import shutil

    missing = [t for t in ("chromium", "chromedriver") if not shutil.which(t)]
    if importlib.util.find_spec("selenium") is None:
        missing.append("selenium (pip, the dev extra)")
    if missing:
        msg = f"no {', '.join(missing)}; install with: {APT}"
        if os.environ.get("HEVO_REQUIRE_TOOLCHAINS"):
            pytest.fail(msg)
        pytest.skip(msg)


QUIET = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False, jbot_compat=False)


def arena(rects, start, *, lights=None, teammate=None, ir_row=0, goal=(10.0, 10.0), seed=1):
    """One sample: given rectangles and start pose, no goal region, fixed IR row, no gain offset."""
    b = SampleBuilder()
    b.add(
        rects=np.asarray(rects, dtype=float).reshape(-1, 4),
        start=start,
        goal=goal,
        goal_dist=1.0,
        region_geom=(-100.0, -100.0, 200.0, 200.0),
        region_labels=np.array([[REGION_NEUTRAL]], dtype=np.int8),
        region_outside=REGION_NEUTRAL,
        lights=None if lights is None else np.asarray(lights, dtype=float),
        teammate=teammate,
        ir_rows=np.full(4, ir_row),
        ir_offsets=np.zeros(4),
        seed=seed,
        cfg=0,
    )
    return b.build()


def constant_genome(o_left: float, o_right: float, n_in: int = 4, hidden: int = 2) -> np.ndarray:
    """A textbook-mode CTRNN whose outputs are constant: all weights 0, output biases logit(o)."""
    lay = Layout(n_in, hidden, 2)
    g = np.zeros(lay.genome_length)
    g[-2] = np.log(o_left / (1 - o_left))
    g[-1] = np.log(o_right / (1 - o_right))
    return g


def run_one(genome, batch, steps, params=QUIET, inputs=(0, 1, 2, 3), hidden=2):
    out, rec = simulate(genome, batch, program=ctrnn_program(inputs, hidden), steps=steps, params=params, record=1)
    return out, rec


@pytest.fixture
def one_thread():
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)


def outcomes(n: int | None = None, **kw) -> Outcomes:
    """Hand-built episode outcomes: zeros (phase minima NaN) but for the fields given."""
    n = n if n is not None else len(next(iter(kw.values())))
    base = dict(
        steps=np.zeros(n, int), status=np.zeros(n, int), final_dist=np.zeros(n), min_dist=np.zeros(n),
        collisions=np.zeros(n, int), sample=np.arange(n), genome=np.zeros(n, int), phase=np.zeros(n, int),
        phase_steps=np.zeros((n, MAX_PHASES), int), phase_min_dist=np.full((n, MAX_PHASES), np.nan),
        phase_valid=np.zeros((n, MAX_PHASES), int), phase_invalid=np.zeros((n, MAX_PHASES), int),
        cleaned=np.zeros(n, int), crossings=np.zeros(n, int), doors_opened=np.zeros(n, int),
        final_xy=np.zeros((n, 2)),
    )  # fmt: skip
    base.update({k: np.asarray(v) for k, v in kw.items()})
    return Outcomes(**base)
