"""The IR sensors, the near-robot sensor and the two rooms' dust and button sensors (docs/simulator.md); the
light sensors are in hevo/sim/light.py.

IR: ray casts against the arena's rectangles read through the sensor tables.  One definition for the batched
kernel (hevo/sim/kernel.py inlines `ir_sensors` into its step) and the virtual e-puck (hevo/robot/virtual.py
calls `ir_at_pose` at its pymunk body's pose, and `near_robot`), so both read the same values at the same pose
and, from the same generator state, the same noise.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hevo.sim.geometry import MISS, inverse, ray_rect
from hevo.sim.jitopts import FASTMATH, fmax, fmin
from hevo.sim.params import (
    P_BUTTON_CONE,
    P_BUTTON_RANGE,
    P_DUST_CONE,
    P_DUST_RANGE,
    P_IR_MIN_COS,
    P_IR_NOISE,
    P_IR_OPENING,
    P_IR_RANGE,
    P_JBOT_SENSORS,
    P_ROOM_GAIN_NOISE,
    P_ROOM_NOISE,
)
from hevo.sim.rng import normal
from hevo.sim.tables import ir_raw, ir_raw_jbot, raw_to_input
from hevo.sim.world import BUTTON_ANGLES_DEG, DUST_ANGLES_DEG, ROBOT_RADIUS, SENSORS

N_RAYS = 7  # per sensor, fanned over its opening
N_IR_RAYS = 4 * N_RAYS  # the kernel's four sensors
DUST0 = SENSORS.index("dust_0")
BUTTON0 = SENSORS.index("button_left")
# the dust and button sensors' directions in the robot's frame (cos, sin)
DUST_AXES = np.array([(np.cos(a), np.sin(a)) for a in np.radians(DUST_ANGLES_DEG)])
BUTTON_AXES = np.array([(np.cos(a), np.sin(a)) for a in np.radians(BUTTON_ANGLES_DEG)])


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def ray_fan(opening_deg):
    """Cosine and sine of each ray's angle from its sensor's axis: N_RAYS evenly over the opening."""
    half = np.radians(opening_deg) / 2.0
    ray_cos = np.empty(N_RAYS)
    ray_sin = np.empty(N_RAYS)
    for r in range(N_RAYS):
        a = -half + r * (2.0 * half / (N_RAYS - 1))
        ray_cos[r] = np.cos(a)
        ray_sin[r] = np.sin(a)
    return ray_cos, ray_sin


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def directions(angles_deg):
    """Cosine and sine of each sensor's angle on the body, from forward, left positive."""
    n = angles_deg.shape[0]
    c = np.empty(n)
    s = np.empty(n)
    for k in range(n):
        a = np.radians(angles_deg[k])
        c[k] = np.cos(a)
        s[k] = np.sin(a)
    return c, s


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def ir_sensors(
    s, x, y, cos_t, sin_t, rects, cand_lo, cand_hi, items, ray_cos, ray_sin, sens_cos, sens_sin,
    dist_cm, row_coef, avg_coef, row_of, offsets, p, rng, vals, rays, near, out, rect_door, doors_open, n_sens,
):  # fmt: skip
    """The IR readings of the first `n_sens` sensors of `sens_cos`/`sens_sin` (the kernel's four, passed as a
    constant that the inlined loops unroll over; the virtual e-puck's eight): per ray the nearest valid hit,
    mapped through the sensor's row; the mean of the top 4 of 7 rays.

    All the rays (4 x 7 in the kernel) are cast together against every rectangle within reach of the body: one
    loop over walls, branch-free over the rays, which vectorises.  A rectangle out of a ray's reach reads MISS,
    so testing more of them than each sensor needs changes no reading."""
    ir_range = p[P_IR_RANGE]
    min_cos = p[P_IR_MIN_COS]
    noise = p[P_IR_NOISE] != 0.0
    jbot_sensors = p[P_JBOT_SENSORS] != 0.0
    # narrow phase: the rectangles within reach of any sensor (the sensors sit on the body edge)
    reach = ir_range + ROBOT_RADIUS
    n_near = 0
    for c in range(cand_lo, cand_hi):
        q = items[c]
        if doors_open and rect_door[q]:
            continue
        ex = fmax(fmax(rects[q, 0] - x, 0.0), x - rects[q, 2])
        ey = fmax(fmax(rects[q, 1] - y, 0.0), y - rects[q, 3])
        if ex * ex + ey * ey <= reach * reach:
            near[n_near] = q
            n_near += 1
    if n_near == 0:  # nothing in reach: every ray misses and reads 0, and no noise is drawn for a miss
        for k in range(n_sens):
            out[k] = 0.0
        return
    n_rays = n_sens * N_RAYS
    for k in range(n_sens):
        # sensor origin on the body edge, its rays fanned about its axis
        sc = cos_t * sens_cos[k] - sin_t * sens_sin[k]
        ss = sin_t * sens_cos[k] + cos_t * sens_sin[k]
        ox = x + ROBOT_RADIUS * sc
        oy = y + ROBOT_RADIUS * ss
        for r in range(N_RAYS):
            q = k * N_RAYS + r
            rays[0, q] = ox
            rays[1, q] = oy
            rays[2, q] = sc * ray_cos[r] - ss * ray_sin[r]
            rays[3, q] = ss * ray_cos[r] + sc * ray_sin[r]
    for q in range(n_rays):
        rays[4, q] = inverse(rays[2, q])
        rays[5, q] = inverse(rays[3, q])
        vals[q] = MISS
    for c in range(n_near):
        q = near[c]
        x0 = rects[q, 0]
        y0 = rects[q, 1]
        x1 = rects[q, 2]
        y1 = rects[q, 3]
        for r in range(n_rays):
            t = ray_rect(
                rays[0, r],
                rays[1, r],
                rays[2, r],
                rays[3, r],
                rays[4, r],
                rays[5, r],
                ir_range,
                x0,
                y0,
                x1,
                y1,
                min_cos,
            )
            vals[r] = fmin(vals[r], t)
    for k in range(n_sens):
        row = row_of[s, k]
        gain = 1.0 + offsets[s, k]
        v0 = k * N_RAYS
        for r in range(v0, v0 + N_RAYS):
            if vals[r] > ir_range:
                vals[r] = -np.inf  # a miss: below every raw value, read as 0
                continue
            d = vals[r] * 100.0
            z = normal(rng) if noise else 0.0
            raw = ir_raw_jbot(dist_cm, row_coef, row, d, z) if jbot_sensors else ir_raw(dist_cm, row_coef, row, d, z)
            vals[r] = raw * gain
        # the mean of the 4 highest inputs of 7: raw_to_input never falls as the raw value rises (but by rounding
        # at a segment's end), so they are the inputs of the 4 highest raw values (insertion sort descending), and
        # only those 4 are converted
        for i in range(v0 + 1, v0 + N_RAYS):
            v = vals[i]
            j = i - 1
            while j >= v0 and vals[j] < v:
                vals[j + 1] = vals[j]
                j -= 1
            vals[j + 1] = v
        acc = 0.0
        for r in range(v0, v0 + 4):
            acc += raw_to_input(dist_cm, avg_coef, vals[r])
        out[k] = 0.25 * acc


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH)
def ir_at_pose(x, y, th, rects, angles_deg, rows, offsets, dist_cm, row_coef, avg_coef, p, rng):
    """The readings of IR sensors at `angles_deg` (their reference rows and gain offsets beside them) of a robot
    at (x, y, th) among `rects`, every rectangle a candidate, the IR table's arrays (`IRTable.distances_cm`,
    `row_coef`, `avg_coef`) given: the kernel's computation at one pose.  Noise, when
    `p` has it on, is drawn from `rng` (hevo.sim.rng's state) sensor by sensor in the order given."""
    n = angles_deg.shape[0]
    ray_cos, ray_sin = ray_fan(p[P_IR_OPENING])
    sens_cos, sens_sin = directions(angles_deg)
    n_rects = rects.shape[0]
    items = np.arange(n_rects)
    out = np.empty(n)
    ir_sensors(
        0, x, y, np.cos(th), np.sin(th), rects, 0, n_rects, items, ray_cos, ray_sin, sens_cos, sens_sin,
        dist_cm, row_coef, avg_coef, rows.reshape(1, n), offsets.reshape(1, n), p, rng, np.empty(n * N_RAYS),
        np.empty((6, n * N_RAYS)), np.empty(fmax(n_rects, 1), dtype=np.int64), out, np.zeros(fmax(n_rects, 1),
        dtype=np.bool_), False, n,
    )  # fmt: skip
    return out


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def near_robot(t, x, y, tx, ty, seen, lost, trail, lag, reach):
    """The near-robot sensor at cycle t: 1 while the teammate's centre (tx, ty) is within `reach` of the robot's,
    until it has been seen and lost again.  Once found the teammate follows the robot `lag` cycles behind,
    along `trail` (the robot's positions, written at t % (lag + 1) after each move).
    Returns `(reading, tx, ty, seen, lost)`."""
    near = 0.0
    if np.isnan(tx):
        return near, tx, ty, seen, lost
    if seen and lag > 0:  # the found teammate follows the robot's trail
        tx = trail[(t + 1) % (lag + 1), 0]
        ty = trail[(t + 1) % (lag + 1), 1]
    if not lost:
        if (x - tx) ** 2 + (y - ty) ** 2 <= reach**2:
            near = 1.0
            if not seen:
                seen = True
                for q in range(lag + 1):
                    trail[q, 0] = tx
                    trail[q, 1] = ty
        elif seen:
            lost = True
    return near, tx, ty, seen, lost


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def light_type(sv, k0, axes, ct, st, dx, dy, d, reach, half, noise, gain_noise, rng):
    """One object seen by the cone sensors sv[k0 : k0 + len(axes)] as JBotEvolver's LightTypeSensor sees it
    (d9539d0): (reach - d) / reach * cos(a * (pi/2) / (2 half)) where a, the angle off a sensor's axis, is
    inside +-half, d from the robot's centre, plus N(0, noise) clipped to [0, 1] (LightTypeSensor's 0.01), then
    times (1 + N(0, gain_noise)) (ConeTypeSensor.calculateSourceContributions, whose NOISESTDEV is its own 0.05);
    each sensor keeps its strongest object.  `axes` are the sensors' directions in the robot's frame, (ct, st)
    the robot's heading; cos a from the dot product, so no angle is computed for the objects out of a cone."""
    if d >= reach:
        return
    vx, vy = (dx / d, dy / d) if d > 0.0 else (1.0, 0.0)
    base = (reach - d) / reach
    cos_half = np.cos(half)
    r = (np.pi / 2.0) / (2.0 * half)
    for k in range(axes.shape[0]):
        c = (ct * axes[k, 0] - st * axes[k, 1]) * vx + (st * axes[k, 0] + ct * axes[k, 1]) * vy
        if c <= cos_half:
            continue
        v = base * (c if abs(r - 1.0) < 1e-12 else np.cos(np.arccos(fmin(c, 1.0)) * r))
        if noise > 0.0:
            v = fmin(fmax(v + noise * normal(rng), 0.0), 1.0)
        if gain_noise > 0.0:
            v *= 1.0 + gain_noise * normal(rng)
        sv[k0 + k] = fmax(sv[k0 + k], v)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def room_sensors(x, y, th, spots, alive, buttons, s, p, sv, rng):
    """Two rooms (paper §7): 8 dust sensors every 45 degrees and 2 button sensors at +-30 degrees, each the
    strongest reading of the objects in its cone.  Under JBotEvolver's sensors (`jbot_sensors`) every object
    counts as LightTypeSensor counts it (`light_type`); under hevo 0.1's: 1 - d / range, d from the body edge
    for a spot, from the centre for the nearest button only."""
    jbot = p[P_JBOT_SENSORS] != 0.0
    noise = p[P_ROOM_NOISE]
    gain_noise = p[P_ROOM_GAIN_NOISE]
    rng_d = p[P_DUST_RANGE]
    half_d = np.radians(p[P_DUST_CONE])
    dust_cos = np.cos(half_d)
    ct = np.cos(th)
    st = np.sin(th)
    for k in range(DUST0, BUTTON0 + 2):
        sv[k] = 0.0
    for q in range(spots.shape[0]):
        if not alive[q]:
            continue
        dx = spots[q, 0] - x
        dy = spots[q, 1] - y
        dc = np.sqrt(dx * dx + dy * dy)
        if jbot:
            light_type(sv, DUST0, DUST_AXES, ct, st, dx, dy, dc, rng_d, half_d, noise, gain_noise, rng)
            continue
        d = fmax(dc - ROBOT_RADIUS, 0.0)
        if d > rng_d:
            continue
        for k in range(8):
            a = th + np.radians(45.0 * k)
            if dc <= 1e-9 or (dx * np.cos(a) + dy * np.sin(a)) / dc >= dust_cos:
                sv[DUST0 + k] = fmax(sv[DUST0 + k], 1.0 - d / rng_d)
    reach = p[P_BUTTON_RANGE]
    half_b = np.radians(p[P_BUTTON_CONE])
    best = -1
    bd = 1e300
    for q in range(buttons.shape[1]):
        if np.isnan(buttons[s, q, 0]):
            continue
        dx = buttons[s, q, 0] - x
        dy = buttons[s, q, 1] - y
        dq = np.sqrt(dx * dx + dy * dy)
        if jbot:
            light_type(sv, BUTTON0, BUTTON_AXES, ct, st, dx, dy, dq, reach, half_b, noise, gain_noise, rng)
        elif dq < bd:
            bd = dq
            best = q
    if jbot or best < 0 or bd > reach:
        return
    button_cos = np.cos(half_b)
    for k in range(2):
        a = th + np.radians(30.0 if k == 0 else -30.0)
        dx = buttons[s, best, 0] - x
        dy = buttons[s, best, 1] - y
        if bd <= 1e-9 or (dx * np.cos(a) + dy * np.sin(a)) / bd >= button_cos:
            sv[BUTTON0 + k] = 1.0 - bd / reach


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def lag_room(sv, ring, slot):
    """JBotEvolver's `lagbuffer`: the dust and button readings of `ring`'s length cycles ago (0 at first)."""
    for k in range(DUST0, BUTTON0 + 2):
        old = ring[slot, k - DUST0]
        ring[slot, k - DUST0] = sv[k]
        sv[k] = old
