"""The light sensors and their IR boost (docs/simulator.md, "Light sensors"): JBotEvolver's EpuckLightSensor
under `rules: jbotevolver`, hevo 0.1's flash detector under `rules: hevo-0.1`.

Two lateral sensors, side 0 at +90 deg (left) and side 1 at -90 deg (right).  A sensed light also raises the
lateral IR reading on its side (or the other side's, with `light_crossed`), as a light flash does to an e-puck's
IR receivers.  The kernel inlines `light_sensors` into its step, with a light state per episode
(`new_light_state`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hevo.sim.jitopts import FASTMATH, fmax, fmin
from hevo.sim.params import (
    P_IR_NOISE,
    P_LIGHT_BAND,
    P_LIGHT_BOOST,
    P_LIGHT_CROSSED,
    P_LIGHT_LATCH,
    P_LIGHT_RANGE,
    P_LIGHT_THRESHOLD,
)
from hevo.sim.rng import normal, uniform
from hevo.sim.tables import light_input
from hevo.sim.world import ROBOT_RADIUS

# JBotEvolver's ClosePhysicalObjects as EpuckLightSensor's config drives it (range=0.1): a light is due again
# d / LIGHT_CHECK_SPEED cycles after a look (twice the simulator's 0.5 m/s top speed, per cycle), left out while
# due later than LIGHT_VISIBLE cycles ahead (range / 0.1 m/s + 5) and back when due within LIGHT_RECHECK
LIGHT_CHECK_SPEED, LIGHT_VISIBLE, LIGHT_RECHECK = 0.1, 6.0, 1.0
JBOT_REACH = 0.14  # m: EpuckLightSensor's range as the configs set it

# One episode's light sensing, in two arrays (numba's parallel loops mishandle tuples of arrays that are
# written): `lamps` (one row per light): ON 0 dark, 1 flashing, 2 spent (the robot passed its band), USED 1 once
# read 1 (ignored from then on), DUE and FAR (JBotEvolver's schedule); `eyes` (one row per sensor): LATCH, ROW
# (its row of the light table), LAST (what it read of the last light it looked at), READ (this cycle's
# reading), PREV (the last cycle's), SX, SY (the last sensor position JBotEvolver computed, in row 0).
ON, USED, DUE, FAR = range(4)
LATCH, ROW, LAST, READ, PREV, SX, SY = range(7)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def new_light_state(n_lights):
    """`(lamps, eyes)` at the start of a sample: every light dark, nothing read."""
    return np.zeros((fmax(n_lights, 1), 4)), np.zeros((2, 7))


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def draw_light_rows(rng, n_rows, eyes):
    """Each light sensor's row of the light table, the first draws of an episode's stream (JBotEvolver's
    EpuckLightSensor picks one of its rows per sensor and sample)."""
    for j in range(2):
        eyes[j, ROW] = fmin(int(uniform(rng) * n_rows), n_rows - 1)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def light_boost(ir, k, boost, rng, clamp, noise):
    """A sensed flash also raises a lateral IR reading: (r + (1 - r) * boost) * (1 + 0.1 N), capped at 1 in
    hevo 0.1's model (JBotEvolver's is not); N only with the IR noise on."""
    v = (ir[k] + (1.0 - ir[k]) * boost) * (1.0 + 0.1 * normal(rng) if noise else 1.0)
    ir[k] = fmin(1.0, v) if clamp else v


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _pass_bands(lamps, y, lights, l0, n_l, band):
    """A light flashes while the robot is within its band (|y - light y| < band), and is spent once it left."""
    for li in range(n_l):
        inband = abs(y - lights[l0 + li, 1]) < band
        if lamps[li, ON] == 0 and inband:
            lamps[li, ON] = 1
        elif lamps[li, ON] == 1 and not inband:
            lamps[li, ON] = 2


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def jbot_lights(lamps, eyes, x, y, th, lights, l0, n_l, ldist, lref, lstd, cone_cos, rng, noise, t):
    """JBotEvolver's EpuckLightSensor over the lights that are on: sensors at +-90 deg on the body edge, a light
    within 0.14 m and the cone read through the sensor's row of the light table (tables.light_input).  The
    first reading of 1 makes the light ignored from then on, by both sensors.  `eyes[j, LAST]` is what sensor j
    read of the last light it looked at, as EpuckIRSensor's boost reads it; `eyes[j, READ]` its largest reading.

    A light is looked at only while JBotEvolver's ClosePhysicalObjects lists it (the paper's code, d9539d0):
    after each look it is due again at t + d / 0.1 m, d its distance from (SX, SY) — the last sensor position
    the sensor computed, which it computes only for a light that is on, so (0, 0) until then — and a light due
    later than t + 6 is left out until t + 1 reaches that time (DUE, FAR).  Lights far from (0, 0),
    as the T-maze's are, are therefore looked at only every 8-12 cycles until one has been seen on."""
    for j in range(2):
        eyes[j, READ] = 0.0
        eyes[j, LAST] = 0.0
    for li in range(n_l):
        if lamps[li, FAR] != 0 and lamps[li, DUE] <= t + LIGHT_RECHECK:
            lamps[li, FAR] = 0
    for li in range(n_l):
        if lamps[li, FAR] != 0:
            continue
        for j in range(2):
            res = 0.0
            if lamps[li, ON] == 1:
                a = th + (0.5 * np.pi if j == 0 else -0.5 * np.pi)
                ca = np.cos(a)
                sa = np.sin(a)
                eyes[0, SX] = x + ROBOT_RADIUS * ca
                eyes[0, SY] = y + ROBOT_RADIUS * sa
                if lamps[li, USED] == 0:
                    dx = lights[l0 + li, 0] - eyes[0, SX]
                    dy = lights[l0 + li, 1] - eyes[0, SY]
                    d = np.sqrt(dx * dx + dy * dy)
                    if d < JBOT_REACH and (d <= 0.0 or (dx * ca + dy * sa) / d > cone_cos):
                        z = normal(rng) if noise else 0.0
                        row = int(eyes[j, ROW])
                        res = light_input(ldist, lref[row], lstd[row], d * 100.0, z)
                        if res == 1.0:
                            lamps[li, USED] = 1
            eyes[j, LAST] = res
            eyes[j, READ] = fmax(eyes[j, READ], res)
        d = np.sqrt((lights[l0 + li, 0] - eyes[0, SX]) ** 2 + (lights[l0 + li, 1] - eyes[0, SY]) ** 2)
        lamps[li, DUE] = t + d / LIGHT_CHECK_SPEED
        lamps[li, FAR] = 1 if lamps[li, DUE] > t + LIGHT_VISIBLE else 0


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def light_sensors(lamps, eyes, t, x, y, th, cos_t, sin_t, lights, l0, n_l, ir, sv, rng, p, ldist, lref, lstd,
                  cone_cos, jbot):  # fmt: skip
    """One cycle of the light sensors of a robot at (x, y, th): boosts the lateral IR readings `ir` (the
    kernel's four) and writes the two light inputs to sv[4], sv[5].  `cone_cos`: the cosine of the cone's
    half-angle; `jbot`: JBotEvolver's sensor (else hevo 0.1's)."""
    crossed = p[P_LIGHT_CROSSED] != 0.0
    noise = p[P_IR_NOISE] != 0.0
    latch_steps = int(p[P_LIGHT_LATCH])
    if jbot:
        # EpuckIRSensor updates before EpuckLightSensor: the boost comes from the light sensors' last step
        if eyes[0, LAST] > 0.0:
            light_boost(ir, 1 if crossed else 2, p[P_LIGHT_BOOST], rng, False, noise)
        if eyes[1, LAST] > 0.0:
            light_boost(ir, 2 if crossed else 1, p[P_LIGHT_BOOST], rng, False, noise)
        _pass_bands(lamps, y, lights, l0, n_l, p[P_LIGHT_BAND])
        jbot_lights(lamps, eyes, x, y, th, lights, l0, n_l, ldist, lref, lstd, cone_cos, rng, noise, float(t))
        for side in range(2):  # EpuckLightSensor's fixedvalue: a reading of 1 held for `light_latch` steps
            if eyes[side, LATCH] < latch_steps and (eyes[side, PREV] == 1.0 or eyes[side, READ] == 1.0):
                eyes[side, LATCH] += 1
                eyes[side, READ] = 1.0
            else:
                eyes[side, LATCH] = 0
            eyes[side, PREV] = eyes[side, READ]
        for side in range(2):
            sv[4 + side] = eyes[side, READ]
        return
    # hevo 0.1: a light in band, within range and in a lateral cone latches its side for `light_latch` steps,
    # once per light
    sensed0 = False
    sensed1 = False
    _pass_bands(lamps, y, lights, l0, n_l, p[P_LIGHT_BAND])
    for li in range(n_l):
        if lamps[li, ON] != 1:
            continue
        dx = lights[l0 + li, 0] - x
        dy = lights[l0 + li, 1] - y
        d = np.sqrt(dx * dx + dy * dy)
        reading = 1.0 - d / p[P_LIGHT_RANGE]
        if reading <= p[P_LIGHT_THRESHOLD] or d <= 0.0:
            continue
        # cos of the angle between the light and each lateral direction (left = +90 deg)
        c_left = (dx * -sin_t + dy * cos_t) / d
        for side in range(2):
            cc = c_left if side == 0 else -c_left
            if cc >= cone_cos:
                if side == 0:
                    sensed0 = True
                else:
                    sensed1 = True
                if lamps[li, USED] == 0:
                    lamps[li, USED] = 1
                    eyes[side, LATCH] = latch_steps
    # IR index 2 = left lateral, 1 = right lateral
    if sensed0:
        light_boost(ir, 1 if crossed else 2, p[P_LIGHT_BOOST], rng, True, noise)
    if sensed1:
        light_boost(ir, 2 if crossed else 1, p[P_LIGHT_BOOST], rng, True, noise)
    for side in range(2):
        sv[4 + side] = 1.0 if eyes[side, LATCH] > 0 else 0.0
        if eyes[side, LATCH] > 0:
            eyes[side, LATCH] -= 1
