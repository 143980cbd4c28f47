"""The batched simulator: whole episodes of e-pucks driven by CTRNNs, one compiled call, parallel over episodes.

Step order as JBotEvolver ran it (docs/simulator.md): sensors -> controller -> actuators -> move -> collisions ->
fitness bookkeeping.  The robot moves with the wheel speeds set in the *previous* step (one step of actuation
latency).  Each episode draws its noise from its own generator seeded by its sample, so results do not
depend on the number of threads, and every genome meets the same noise on the same sample (common random
numbers).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hevo.controller.fixed import FixedProgram
from hevo.controller.fixed_nb import arrays as fixed_arrays
from hevo.controller.fixed_nb import fixed_reset, fixed_step
from hevo.controller.program import (
    K_DIRECT,
    K_ISTATE,
    K_KIND,
    K_PARAM,
    K_PP,
    KIND_ARBITRATOR,
    PP_OFFLINE,
    PP_STEER,
    Program,
    max_inputs,
    program_reset,
    program_step,
)
from hevo.sim.geometry import GRID_CELL, grid_cell, push_out
from hevo.sim.jitopts import FASTMATH
from hevo.sim.outcomes import Outcomes, Recording
from hevo.sim.params import (
    P_BUTTON_CONE,
    P_BUTTON_RANGE,
    P_CLEAN_REACH,
    P_DOOR_OPEN,
    P_DUST_CONE,
    P_DUST_MAX,
    P_DUST_PERIOD,
    P_DUST_RANGE,
    P_END_ON_COLLISION,
    P_IR_NOISE,
    P_IR_OPENING,
    P_JBOT,
    P_JBOT_SENSORS,
    P_LIGHT_BAND,
    P_LIGHT_BOOST,
    P_LIGHT_CONE,
    P_LIGHT_CROSSED,
    P_LIGHT_LATCH,
    P_LIGHT_RANGE,
    P_LIGHT_THRESHOLD,
    P_MAX_SPEED,
    P_NEAR_RANGE,
    P_TEAMMATE_LAG,
    P_WHEEL_NOISE,
    SimParams,
)
from hevo.sim.rng import normal, uniform
from hevo.sim.sensors import N_IR_RAYS, directions, ir_sensors, ray_fan
from hevo.sim.tables import (
    IRTable,
    default_ir_table,
    default_light_table,
    light_input,
)
from hevo.sim.world import (
    AXLE,
    COLLIDED,
    DT,
    IR_ANGLES_DEG,
    MAX_PHASES,
    REACHED_GOAL,
    REGION_ADVANCE,
    REGION_GOAL,
    REGION_WRONG,
    ROBOT_RADIUS,
    SENSORS,
    TIME_EXPIRED,
    WRONG_WAY,
    SampleBatch,
)

N_SENSORS = len(SENSORS)
DUST0 = SENSORS.index("dust_0")
BUTTON0 = SENSORS.index("button_left")
# JBotEvolver's ClosePhysicalObjects as EpuckLightSensor's config drives it (range=0.1): a light is due again
# d / LIGHT_CHECK_SPEED cycles after a look (twice the simulator's 0.5 m/s top speed, per cycle), left out while
# due later than LIGHT_VISIBLE cycles ahead (range / 0.1 m/s + 5) and back when due within LIGHT_RECHECK
LIGHT_CHECK_SPEED, LIGHT_VISIBLE, LIGHT_RECHECK = 0.1, 6.0, 1.0
IR_ANGLES_DEG_ARR = np.array(IR_ANGLES_DEG)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _region(geom, shape, outside, start, labels, s, x, y, layer_off):
    i = int(np.floor((x - geom[s, 0]) / geom[s, 2]))
    j = int(np.floor((y - geom[s, 1]) / geom[s, 3]))
    if i < 0 or j < 0 or i >= shape[s, 0] or j >= shape[s, 1]:
        return outside[s]
    return labels[start[s] + layer_off + j * shape[s, 0] + i]


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def draw_light_rows(rng, n_rows, lrow):
    """Each light sensor's row of the light table, the first draws of an episode's stream (JBotEvolver's
    EpuckLightSensor picks one of its rows per sensor and sample)."""
    for j in range(2):
        lrow[j] = min(int(uniform(rng) * n_rows), n_rows - 1)


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _light_boost(ir, k, boost, rng, clamp, noise):
    """A sensed flash also raises a lateral IR reading: (r + (1 - r) * boost) * (1 + 0.1 N), capped at 1 in
    hevo 0.1's model (JBotEvolver's is not); N only with the IR noise on."""
    v = (ir[k] + (1.0 - ir[k]) * boost) * (1.0 + 0.1 * normal(rng) if noise else 1.0)
    ir[k] = min(1.0, v) if clamp else v


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def _jbot_lights(x, y, th, lights, l0, n_l, light_state, light_used, lrow, ldist, lref, lstd, cone_cos, rng,
                 noise, last, reading, t, sched, far, spos):  # fmt: skip
    """JBotEvolver's EpuckLightSensor over the lights that are on: sensors at +-90 deg on the body edge, a light
    within 0.14 m and the cone read through the sensor's row of the light table (tables.light_input).  The
    first reading of 1 makes the light ignored from then on, by both sensors.  `last[j]` is what sensor j read
    of the last light it looked at, as EpuckIRSensor's boost reads it; `reading[j]` its largest reading.

    A light is looked at only while JBotEvolver's ClosePhysicalObjects lists it (the paper's code, d9539d0):
    after each look it is due again at t + d / 0.1 m, d its distance from `spos` — the last sensor position the
    sensor computed, which it computes only for a light that is on, so (0, 0) until then — and a light due
    later than t + 6 is left out until t + 1 reaches that time (`sched`, `far`).  Lights far from (0, 0), as
    the T-maze's are, are therefore looked at only every 8-12 cycles until one has been seen on."""
    reach = 0.14
    for j in range(2):
        reading[j] = 0.0
        last[j] = 0.0
    for li in range(n_l):
        if far[li] and sched[li] <= t + LIGHT_RECHECK:
            far[li] = False
    for li in range(n_l):
        if far[li]:
            continue
        for j in range(2):
            res = 0.0
            if light_state[li] == 1:
                a = th + (0.5 * np.pi if j == 0 else -0.5 * np.pi)
                ca = np.cos(a)
                sa = np.sin(a)
                spos[0] = x + ROBOT_RADIUS * ca
                spos[1] = y + ROBOT_RADIUS * sa
                if not light_used[li]:
                    dx = lights[l0 + li, 0] - spos[0]
                    dy = lights[l0 + li, 1] - spos[1]
                    d = np.sqrt(dx * dx + dy * dy)
                    if d < reach and (d <= 0.0 or (dx * ca + dy * sa) / d > cone_cos):
                        z = normal(rng) if noise else 0.0
                        res = light_input(ldist, lref[lrow[j]], lstd[lrow[j]], d * 100.0, z)
                        if res == 1.0:
                            light_used[li] = True
            last[j] = res
            reading[j] = max(reading[j], res)
        d = np.sqrt((lights[l0 + li, 0] - spos[0]) ** 2 + (lights[l0 + li, 1] - spos[1]) ** 2)
        sched[li] = t + d / LIGHT_CHECK_SPEED
        far[li] = sched[li] > t + LIGHT_VISIBLE


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH)
def _room_sensors(x, y, th, spots, alive, buttons, s, p, sv):
    """Two rooms (paper §7): 8 dust sensors (1 - d / range of the nearest spot in each 45-degree cone, d from
    the body edge) and 2 button sensors at +-30 degrees (1 - d / range of the nearest button, in its cone)."""
    dust_cos = np.cos(np.radians(p[P_DUST_CONE]))
    rng_d = p[P_DUST_RANGE]
    for k in range(8):
        sv[DUST0 + k] = 0.0
    for q in range(spots.shape[0]):
        if not alive[q]:
            continue
        dx = spots[q, 0] - x
        dy = spots[q, 1] - y
        dc = np.sqrt(dx * dx + dy * dy)
        d = max(dc - ROBOT_RADIUS, 0.0)
        if d > rng_d:
            continue
        for k in range(8):
            a = th + np.radians(45.0 * k)
            if dc <= 1e-9 or (dx * np.cos(a) + dy * np.sin(a)) / dc >= dust_cos:
                sv[DUST0 + k] = max(sv[DUST0 + k], 1.0 - d / rng_d)
    best = -1
    bd = 1e300
    for q in range(buttons.shape[1]):
        if np.isnan(buttons[s, q, 0]):
            continue
        dq = np.sqrt((buttons[s, q, 0] - x) ** 2 + (buttons[s, q, 1] - y) ** 2)
        if dq < bd:
            bd = dq
            best = q
    button_cos = np.cos(np.radians(p[P_BUTTON_CONE]))
    for k in range(2):
        sv[BUTTON0 + k] = 0.0
        if best < 0 or bd > p[P_BUTTON_RANGE]:
            continue
        a = th + np.radians(30.0 if k == 0 else -30.0)
        dx = buttons[s, best, 0] - x
        dy = buttons[s, best, 1] - y
        if bd <= 1e-9 or (dx * np.cos(a) + dy * np.sin(a)) / bd >= button_cos:
            sv[BUTTON0 + k] = 1.0 - bd / p[P_BUTTON_RANGE]


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, parallel=True)
def run_kernel(
    nodes, links, params, evo_off, evo_len, n_fstate, n_istate, n_xin, valid,
    genomes, ep_genome, ep_sample, steps,
    rects, grid_origin, grid_shape, grid_base, cell_start, items,
    start, waypoints, region_geom, region_shape, region_outside, region_start, region_labels, n_phases,
    phase_on_near, lights, light_start, teammate, ir_rows, ir_offsets, seeds,
    rect_door, areas, dust_events, buttons, goal_radius, goal_on_doors,
    fixed, fnodes, flinks, fparams, frates, flut, f_nh, f_no,
    dist_cm, avg, ref, std, ldist, lref, lstd, p,
    out_steps, out_status, out_final, out_min, out_coll, out_phase, ph_steps, ph_min, ph_valid, ph_invalid,
    out_clean, out_cross, out_doors, out_xy, traj, sens_log, leaf_log,
):  # fmt: skip
    """Run every episode e = (genome ep_genome[e], sample ep_sample[e]) to its end, the controller being the
    compiled program (`hevo.controller.program`) with the genome written at `evo_off` — or, when `fixed`, its quantised
    twin (hevo/controller/fixed_nb.py) fed the sensor values in Q12.

    `traj` (E_rec, steps, 3), `sens_log` (E_rec, steps, N_SENSORS) and `leaf_log` (E_rec, steps: the active
    primitive's row) record the first E_rec episodes.
    """
    root_arb = nodes[0, K_KIND] == KIND_ARBITRATOR
    root_slot = nodes[0, K_ISTATE]
    lag = int(p[P_TEAMMATE_LAG])
    jbot = p[P_JBOT] != 0.0
    ray_cos, ray_sin = ray_fan(p[P_IR_OPENING])
    sens_cos, sens_sin = directions(IR_ANGLES_DEG_ARR)
    cone_cos = np.cos(np.radians(p[P_LIGHT_CONE]))
    latch_steps = int(p[P_LIGHT_LATCH])
    max_speed = p[P_MAX_SPEED]
    ir_noise = p[P_IR_NOISE] != 0.0
    wheel_noise = p[P_WHEEL_NOISE]
    end_on_coll = p[P_END_ON_COLLISION] != 0.0
    dust_max = int(p[P_DUST_MAX])
    period = int(p[P_DUST_PERIOD])
    n_events = dust_events.shape[1]
    n_rec = traj.shape[0]
    max_cand = 1
    for c in range(cell_start.shape[0] - 1):
        max_cand = max(max_cand, cell_start[c + 1] - cell_start[c])

    for e in nb.prange(ep_genome.shape[0]):
        s = ep_sample[e]
        rng = np.empty(1, dtype=np.uint64)
        rng[0] = seeds[s]
        prm = params.copy()
        if evo_off >= 0:
            g = genomes[ep_genome[e]]
            for i in range(evo_len):
                prm[evo_off + i] = g[i]
        fs = np.zeros(n_fstate)
        ist = np.zeros(n_istate, dtype=np.int64)
        x_in = np.empty(n_xin)
        wheels = np.zeros(3)
        trail = np.zeros((lag + 1, 2))
        sv = np.zeros(N_SENSORS)
        vals = np.empty(N_IR_RAYS)
        rays = np.empty((6, N_IR_RAYS))
        ir = np.empty(4)
        near_buf = np.empty(max_cand, dtype=np.int64)
        program_reset(nodes, prm, fs, ist)
        fy = np.zeros(f_nh, dtype=np.int64)
        fz = np.zeros(f_nh, dtype=np.int64)
        fo = np.zeros(f_no, dtype=np.int64)
        fu = np.zeros(f_no, dtype=np.int64)
        fist = np.zeros(n_istate, dtype=np.int64)
        fny = np.zeros(64, dtype=np.int64)
        fout = np.zeros(3, dtype=np.int64)
        xq = np.zeros(N_SENSORS, dtype=np.int64)
        if fixed:
            fixed_reset(fnodes, fparams, flut, fy, fz, fo, fu, fist)

        l0 = light_start[s]
        n_l = light_start[s + 1] - l0
        light_state = np.zeros(max(n_l, 1), dtype=np.int64)  # 0 dark, 1 flashing, 2 spent
        light_used = np.zeros(max(n_l, 1), dtype=np.bool_)
        l_sched = np.zeros(max(n_l, 1))  # when JBotEvolver's sensor looks at each light again (_jbot_lights)
        l_far = np.zeros(max(n_l, 1), dtype=np.bool_)
        l_spos = np.zeros(2)
        latch = np.zeros(2, dtype=np.int64)
        jbot_sensors = p[P_JBOT_SENSORS] != 0.0
        lrow = np.zeros(2, dtype=np.int64)  # each light sensor's row of the light table, drawn per sample
        jb_last = np.zeros(2)
        jb_read = np.zeros(2)
        jb_prev = np.zeros(2)
        if jbot_sensors:
            draw_light_rows(rng, lref.shape[0], lrow)
        for n in range(nodes.shape[0]):  # MoveForwardBehavior's speed, drawn when the sample's controller is made
            if nodes[n, K_PP] == PP_STEER and nodes[n, K_DIRECT] != 0:
                gain = 1.0 + wheel_noise * normal(rng)
                for q in range(2):
                    prm[nodes[n, K_PARAM] + q] = 0.5 + (prm[nodes[n, K_PARAM] + q] - 0.5) * gain
        near_seen = False
        near_lost = False
        tx = teammate[s, 0]
        ty = teammate[s, 1]

        x = start[s, 0]
        y = start[s, 1]
        th = start[s, 2]
        vl_prev = 0.0
        vr_prev = 0.0
        phase = 0
        n_ph = n_phases[s]
        layer = region_shape[s, 0] * region_shape[s, 1]
        gx = waypoints[s, 0, 0]
        gy = waypoints[s, 0, 1]
        dmin = np.sqrt((x - gx) ** 2 + (y - gy) ** 2)
        for q in range(ph_min.shape[1]):
            ph_min[e, q] = np.nan
        # two rooms: dust spots, doors, crossings
        spots = np.zeros((max(dust_max, 1), 2))
        alive = np.zeros(max(dust_max, 1), dtype=np.bool_)
        has_dust = not np.isnan(dust_events[s, 0, 0])
        two_rooms = not np.isnan(areas[s, 0, 0])
        has_buttons = not np.isnan(buttons[s, 0, 0])
        next_event = 0
        door_timer = 0
        last_room = -1
        n_clean = 0
        n_cross = 0
        n_doors = 0
        status = TIME_EXPIRED
        n_coll = 0
        t_used = steps
        t = 0
        while t < steps:
            doors_open = door_timer > 0
            while has_dust and next_event < n_events and next_event * period <= t:
                if not np.isnan(dust_events[s, next_event, 0]) and alive.sum() < dust_max:
                    for q in range(dust_max):
                        if not alive[q]:
                            alive[q] = True
                            spots[q, 0] = dust_events[s, next_event, 0]
                            spots[q, 1] = dust_events[s, next_event, 1]
                            break
                next_event += 1
            cos_t = np.cos(th)
            sin_t = np.sin(th)
            # --- sensors ---
            c = grid_cell(grid_origin, grid_shape, grid_base, s, x, y, GRID_CELL)
            lo = 0
            hi = 0
            if c >= 0:
                lo = cell_start[c]
                hi = cell_start[c + 1]
            ir_sensors(
                s, x, y, cos_t, sin_t, rects, lo, hi, items, ray_cos, ray_sin, sens_cos, sens_sin,
                dist_cm, avg, ref, std, ir_rows, ir_offsets, p, rng, vals, rays, near_buf, ir, rect_door, doors_open, 4,
            )  # fmt: skip
            # light flashes: side 0 = left (+90 deg), side 1 = right (-90 deg)
            crossed = p[P_LIGHT_CROSSED] != 0.0
            if jbot_sensors:
                # EpuckIRSensor updates before EpuckLightSensor: the boost comes from the light sensors' last step
                if jb_last[0] > 0.0:
                    _light_boost(ir, 1 if crossed else 2, p[P_LIGHT_BOOST], rng, False, ir_noise)
                if jb_last[1] > 0.0:
                    _light_boost(ir, 2 if crossed else 1, p[P_LIGHT_BOOST], rng, False, ir_noise)
                for li in range(n_l):
                    inband = abs(y - lights[l0 + li, 1]) < p[P_LIGHT_BAND]
                    if light_state[li] == 0 and inband:
                        light_state[li] = 1
                    elif light_state[li] == 1 and not inband:
                        light_state[li] = 2
                _jbot_lights(x, y, th, lights, l0, n_l, light_state, light_used, lrow, ldist, lref, lstd, cone_cos,
                             rng, ir_noise, jb_last, jb_read, float(t), l_sched, l_far, l_spos)  # fmt: skip
                for side in range(2):  # EpuckLightSensor's fixedvalue: a reading of 1 held for `light_latch` steps
                    if latch[side] < latch_steps and (jb_prev[side] == 1.0 or jb_read[side] == 1.0):
                        latch[side] += 1
                        jb_read[side] = 1.0
                    else:
                        latch[side] = 0
                    jb_prev[side] = jb_read[side]
                for k in range(4):
                    sv[k] = ir[k]
                for side in range(2):
                    sv[4 + side] = jb_read[side]
            else:
                sensed0 = False
                sensed1 = False
                for li in range(n_l):
                    lx = lights[l0 + li, 0]
                    ly = lights[l0 + li, 1]
                    inband = abs(y - ly) < p[P_LIGHT_BAND]
                    if light_state[li] == 0 and inband:
                        light_state[li] = 1
                    elif light_state[li] == 1 and not inband:
                        light_state[li] = 2
                    if light_state[li] != 1:
                        continue
                    dx = lx - x
                    dy = ly - y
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
                            if not light_used[li]:
                                light_used[li] = True
                                latch[side] = latch_steps
                # IR index 2 = left lateral, 1 = right lateral
                if sensed0:
                    _light_boost(ir, 1 if crossed else 2, p[P_LIGHT_BOOST], rng, True, ir_noise)
                if sensed1:
                    _light_boost(ir, 2 if crossed else 1, p[P_LIGHT_BOOST], rng, True, ir_noise)
                for k in range(4):
                    sv[k] = ir[k]
                for side in range(2):
                    sv[4 + side] = 1.0 if latch[side] > 0 else 0.0
                    if latch[side] > 0:
                        latch[side] -= 1
            near = 0.0
            if not np.isnan(tx):
                if near_seen and lag > 0:  # the found teammate follows the robot's trail
                    tx = trail[(t + 1) % (lag + 1), 0]
                    ty = trail[(t + 1) % (lag + 1), 1]
                if not near_lost:
                    if (x - tx) ** 2 + (y - ty) ** 2 <= p[P_NEAR_RANGE] ** 2:
                        near = 1.0
                        if not near_seen:
                            near_seen = True
                            for q in range(lag + 1):
                                trail[q, 0] = tx
                                trail[q, 1] = ty
                    elif near_seen:
                        near_lost = True
            sv[6] = near
            if has_dust or has_buttons:
                _room_sensors(x, y, th, spots, alive, buttons, s, p, sv)
            if t < traj.shape[1] and e < n_rec:
                for k in range(N_SENSORS):
                    sens_log[e, t, k] = sv[k]
            # --- controller ---
            if fixed:
                for k in range(N_SENSORS):
                    xq[k] = np.int64(np.floor(sv[k] * 4096.0 + 0.5))
                leaf = fixed_step(fnodes, flinks, fparams, frates, flut, xq, fy, fz, fo, fu, fist, fny, fout, jbot)
                for k in range(3):
                    wheels[k] = fout[k] / 4096.0
                chosen = fist[root_slot] if root_arb else 0
            else:
                leaf = program_step(nodes, links, prm, fs, ist, sv, x_in, wheels, jbot)
                chosen = ist[root_slot] if root_arb else 0
            if e < n_rec and t < leaf_log.shape[1]:
                leaf_log[e, t] = leaf
            ph_steps[e, phase] += 1
            if root_arb:
                if (valid[phase] >> chosen) & 1:
                    ph_valid[e, phase] += 1
                else:
                    ph_invalid[e, phase] += 1
            # --- actuators: move with the previous step's speeds ---
            # a network's command reaches the wheels through the actuator, with its noise, a cycle later; a
            # behaviour that sets the wheels itself (JBotEvolver's) moves the robot now, and the actuator keeps
            # the last network command (DifferentialDriveRobot.updateActuators: move, then apply the actuators)
            vl = vl_prev * (1.0 + wheel_noise * normal(rng))
            vr = vr_prev * (1.0 + wheel_noise * normal(rng))
            vl = min(max(vl, -max_speed), max_speed)
            vr = min(max(vr, -max_speed), max_speed)
            if nodes[leaf, K_DIRECT] != 0:
                vl = (wheels[0] - 0.5) * 2.0 * max_speed
                vr = (wheels[1] - 0.5) * 2.0 * max_speed
            else:
                vl_prev = (wheels[0] - 0.5) * 2.0 * max_speed
                vr_prev = (wheels[1] - 0.5) * 2.0 * max_speed
            if wheels[2] > 0.5:  # the clean actuator: the nearest spot in reach goes, else the robot stops
                best = -1
                bd = p[P_CLEAN_REACH] + ROBOT_RADIUS
                for q in range(dust_max):
                    if alive[q]:
                        dq = np.sqrt((spots[q, 0] - x) ** 2 + (spots[q, 1] - y) ** 2)
                        if dq <= bd:
                            bd = dq
                            best = q
                if best >= 0:
                    alive[best] = False
                    n_clean += 1
                else:
                    vl_prev = 0.0
                    vr_prev = 0.0
            skip = 0
            opened = False
            if nodes[leaf, K_PP] == PP_OFFLINE:  # push button: end result applied, clock advanced
                p0 = nodes[leaf, K_PARAM]
                skip = max(int(prm[p0]) - 1, 0)
                for q in range(buttons.shape[1]):
                    if (buttons[s, q, 0] - x) ** 2 + (buttons[s, q, 1] - y) ** 2 <= prm[p0 + 1] ** 2:
                        opened = True
                if opened:
                    door_timer = int(p[P_DOOR_OPEN]) + 1
                    n_doors += 1
                vl_prev = 0.0
                vr_prev = 0.0
            v = 0.5 * (vl + vr)
            x += DT * v * cos_t
            y += DT * v * sin_t
            th += DT * (vr - vl) / AXLE
            # --- collisions ---
            touched = False
            c = grid_cell(grid_origin, grid_shape, grid_base, s, x, y, GRID_CELL)
            if c >= 0:
                for ci in range(cell_start[c], cell_start[c + 1]):
                    q = items[ci]
                    if doors_open and rect_door[q]:
                        continue
                    x, y, hit = push_out(x, y, ROBOT_RADIUS, rects[q, 0], rects[q, 1], rects[q, 2], rects[q, 3])
                    touched = touched or hit
            if e < n_rec:
                for q in range(t, min(t + skip + 1, traj.shape[1])):
                    traj[e, q, 0] = x
                    traj[e, q, 1] = y
                    traj[e, q, 2] = th
                    if q > t:
                        leaf_log[e, q] = leaf
                        for k in range(N_SENSORS):
                            sens_log[e, q, k] = sv[k]
            t += skip
            door_timer = max(door_timer - 1 - skip, 0)
            if two_rooms:
                room = -1
                for q in range(2):
                    if areas[s, q, 0] <= x <= areas[s, q, 2] and areas[s, q, 1] <= y <= areas[s, q, 3]:
                        room = q
                if room >= 0:
                    if last_room >= 0 and room != last_room:
                        n_cross += 1
                    last_room = room
            if lag > 0:
                trail[t % (lag + 1), 0] = x
                trail[t % (lag + 1), 1] = y
            # --- fitness bookkeeping ---
            d = np.sqrt((x - gx) ** 2 + (y - gy) ** 2)
            dmin = min(dmin, d)
            ph_min[e, phase] = dmin
            if touched:
                n_coll += 1
                if end_on_coll:
                    status = COLLIDED
                    t_used = min(t + 1, steps)
                    break
            if (goal_radius[s] > 0.0 and d - ROBOT_RADIUS <= goal_radius[s]) or (opened and goal_on_doors[s]):
                status = REACHED_GOAL
                t_used = min(t + 1, steps)
                break
            lab = _region(
                region_geom, region_shape, region_outside, region_start, region_labels, s, x, y, phase * layer
            )
            advance = (lab == REGION_ADVANCE) or (near > 0.0 and phase == phase_on_near[s])
            if advance and phase + 1 < n_ph:
                phase += 1
                gx = waypoints[s, phase, 0]
                gy = waypoints[s, phase, 1]
                dmin = np.sqrt((x - gx) ** 2 + (y - gy) ** 2)
                ph_min[e, phase] = dmin
            elif lab == REGION_GOAL:
                status = REACHED_GOAL
                t_used = min(t + 1, steps)
                break
            elif lab == REGION_WRONG:
                status = WRONG_WAY
                t_used = min(t + 1, steps)
                break
            t += 1
        if e < n_rec:
            for t in range(t_used, traj.shape[1]):
                traj[e, t, 0] = np.nan
        out_steps[e] = t_used
        out_status[e] = status
        out_final[e] = np.sqrt((x - gx) ** 2 + (y - gy) ** 2)
        out_xy[e, 0] = x
        out_xy[e, 1] = y
        out_min[e] = dmin
        out_coll[e] = n_coll
        out_phase[e] = phase
        out_clean[e] = n_clean
        out_cross[e] = n_cross
        out_doors[e] = n_doors


def ctrnn_program(inputs: list[int] | np.ndarray, hidden: int, outputs: int = 2) -> Program:
    """A single evolved CTRNN driving the wheels (and the clean actuator when `outputs` is 3): the program of
    a behaviour primitive under evolution."""
    from hevo.controller.program import KIND_PRIMITIVE, Node, compile_program

    return compile_program(Node("primitive", KIND_PRIMITIVE, [int(i) for i in inputs], hidden, n_out=outputs))


def simulate(
    genomes: np.ndarray,
    batch: SampleBatch,
    *,
    program: Program,
    steps: int,
    params: SimParams = SimParams(),
    valid: np.ndarray | None = None,
    pairs: tuple[np.ndarray, np.ndarray] | None = None,
    record: int = 0,
    fixed: FixedProgram | None = None,
    ir_table: IRTable | None = None,
) -> tuple[Outcomes, Recording | None]:
    """Evaluate every genome (written into the program's evolving node) on every sample, or on the given
    (genome, sample) pairs.  `valid[phase]` is the bit mask of the root arbitrator's children that are valid in
    that phase (derived fitness).  With `fixed` (the quantised `program`), the fixed-point controller runs.
    `ir_table` is the IR sensors' table (default: the shipped one, docs/sensor-tables.md).

    Returns per-episode outcomes in genome-major order (episode = g * S + s) for the full cross product.
    """
    genomes = np.ascontiguousarray(np.atleast_2d(genomes), dtype=np.float64)
    if program.evolve_offset >= 0 and genomes.shape[1] != program.evolve_length:
        raise ValueError(f"genomes have {genomes.shape[1]} genes, the evolving node needs {program.evolve_length}")
    n_s = batch.size
    if pairs is None:
        ep_g = np.repeat(np.arange(genomes.shape[0], dtype=np.int64), n_s)
        ep_s = np.tile(np.arange(n_s, dtype=np.int64), genomes.shape[0])
    else:
        ep_g, ep_s = (np.asarray(a, dtype=np.int64) for a in pairs)
    n_e = ep_g.shape[0]
    tab = ir_table if ir_table is not None else default_ir_table()
    if batch.ir_rows.size and batch.ir_rows.max() >= tab.ref.shape[0]:
        raise ValueError(f"the samples draw IR row {batch.ir_rows.max()}; the table has {tab.ref.shape[0]}")
    ltab = default_light_table()
    grid = batch.grid()
    vmask = np.zeros(MAX_PHASES, dtype=np.int64) if valid is None else np.asarray(valid, dtype=np.int64)
    out = Outcomes(
        steps=np.zeros(n_e, dtype=np.int64),
        status=np.zeros(n_e, dtype=np.int64),
        final_dist=np.zeros(n_e),
        min_dist=np.zeros(n_e),
        collisions=np.zeros(n_e, dtype=np.int64),
        sample=ep_s,
        genome=ep_g,
        phase=np.zeros(n_e, dtype=np.int64),
        phase_steps=np.zeros((n_e, MAX_PHASES), dtype=np.int64),
        phase_min_dist=np.zeros((n_e, MAX_PHASES)),
        phase_valid=np.zeros((n_e, MAX_PHASES), dtype=np.int64),
        phase_invalid=np.zeros((n_e, MAX_PHASES), dtype=np.int64),
        cleaned=np.zeros(n_e, dtype=np.int64),
        crossings=np.zeros(n_e, dtype=np.int64),
        doors_opened=np.zeros(n_e, dtype=np.int64),
        final_xy=np.zeros((n_e, 2)),
    )
    n_rec = min(record, n_e)
    t_rec = steps if n_rec else 0
    traj = np.zeros((n_rec, t_rec, 3))
    sens = np.zeros((n_rec, t_rec, N_SENSORS))
    leaves = np.full((n_rec, t_rec), -1, dtype=np.int64)
    prog = program
    if fixed is not None:
        if fixed.nodes.shape[0] != prog.size:
            raise ValueError("the fixed-point program is not the quantised twin of `program`")
        farr = fixed_arrays(fixed)
        f_nh, f_no = max(fixed.n_hidden, 1), max(fixed.n_out, 1)
    else:
        farr = (np.zeros((1, 13), np.int64), *(np.zeros(1, np.int64) for _ in range(4)))
        f_nh = f_no = 1
    run_kernel(
        prog.nodes, prog.links, prog.params, prog.evolve_offset, prog.evolve_length, prog.n_fstate,
        prog.n_istate, max_inputs(prog), vmask,
        genomes, ep_g, ep_s, steps,
        batch.rects, grid.origin, grid.shape, grid.cell_base, grid.cell_start, grid.items,
        batch.start, batch.waypoints, batch.region_geom, batch.region_shape, batch.region_outside,
        batch.region_start, batch.region_labels, batch.n_phases, batch.phase_on_near,
        batch.lights, batch.light_start, batch.teammate,
        batch.ir_rows, batch.ir_offsets, batch.seeds,
        batch.rect_door, batch.areas, batch.dust_events, batch.buttons, batch.goal_radius, batch.goal_on_doors,
        fixed is not None, *farr, f_nh, f_no,
        tab.distances_cm, tab.avg, tab.ref, tab.std, ltab.distances_cm, ltab.ref, ltab.std, params.to_array(),
        out.steps, out.status, out.final_dist, out.min_dist, out.collisions, out.phase, out.phase_steps,
        out.phase_min_dist, out.phase_valid, out.phase_invalid, out.cleaned, out.crossings, out.doors_opened,
        out.final_xy, traj, sens, leaves,
    )  # fmt: skip
    if n_rec:
        for e in range(n_rec):
            leaves[e, out.steps[e] :] = -1
    return out, (Recording(traj, sens, leaves) if n_rec else None)
