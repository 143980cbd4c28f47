"""The batched simulator: whole episodes of e-pucks driven by CTRNNs, compiled calls over chunks of episodes on
parallel threads.

Step order as JBotEvolver ran it (docs/simulator.md): sensors -> controller -> actuators -> move -> collisions ->
fitness bookkeeping.  The robot moves with the wheel speeds set in the *previous* step (one step of actuation
latency).  Each episode draws its noise from its own generator seeded by its sample, so results do not
depend on the number of threads, and every genome meets the same noise on the same sample (common random
numbers).

This module is the episode loop and the batch: the step's parts are small compiled functions it inlines —
hevo.sim.sensors (IR, near-robot, dust and buttons), hevo.sim.light (light sensors and their IR boost),
hevo.controller (the tree), hevo.sim.physics (actuators, motion, collisions) and hevo.sim.rules (regions,
phases, the end of a sample, dust, buttons, doors).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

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
from hevo.sim.geometry import GRID_CELL, grid_cell
from hevo.sim.jitopts import FASTMATH, CopyPropagating, fmax, fmin
from hevo.sim.light import draw_light_rows, light_sensors, new_light_state
from hevo.sim.outcomes import Outcomes, Recording
from hevo.sim.params import (
    P_CLEAN_FAIL,
    P_CLEAN_REACH,
    P_CLEAN_STOPS,
    P_DOOR_OPEN,
    P_DUST_MAX,
    P_DUST_PERIOD,
    P_END_ON_COLLISION,
    P_IR_OPENING,
    P_JBOT,
    P_JBOT_SENSORS,
    P_LIGHT_CONE,
    P_MAX_SPEED,
    P_NEAR_RANGE,
    P_ROOM_LAG,
    P_TEAMMATE_LAG,
    P_WHEEL_NOISE,
    SimParams,
)
from hevo.sim.physics import collide, move, wheel_speeds
from hevo.sim.rng import normal, uniform
from hevo.sim.rules import RUNNING, clean_spot, drop_dust, press_button, region, room_of, sample_rules
from hevo.sim.sensors import N_IR_RAYS, directions, ir_sensors, lag_room, near_robot, ray_fan, room_sensors
from hevo.sim.tables import (
    IRTable,
    default_ir_table,
    default_light_table,
)
from hevo.sim.world import (
    IR_ANGLES_DEG,
    MAX_PHASES,
    ROBOT_RADIUS,
    SENSORS,
    TIME_EXPIRED,
    SampleBatch,
)

N_SENSORS = len(SENSORS)
IR_RIGHT, IR_LEFT = SENSORS.index("ir_right"), SENSORS.index("ir_left")  # JBotEvolver's IR sensors 1 and 2
IR_ANGLES_DEG_ARR = np.array(IR_ANGLES_DEG)


@nb.njit(cache=True, error_model="numpy", inline="always")
def log_world(world_log, e, t, doors_open, spots, alive):
    """What a recording shows of the two rooms at cycle t: the doors open (1) or not, each dust slot's spot
    (NaN when the slot is empty)."""
    world_log[e, t, 0] = 1.0 if doors_open else 0.0
    for q in range(fmin(alive.shape[0], (world_log.shape[2] - 1) // 2)):
        world_log[e, t, 1 + 2 * q] = spots[q, 0] if alive[q] else np.nan
        world_log[e, t, 2 + 2 * q] = spots[q, 1] if alive[q] else np.nan


@nb.njit(cache=True, error_model="numpy", fastmath=FASTMATH, nogil=True, pipeline_class=CopyPropagating)
def run_episodes(
    e_lo, e_hi, nodes, links, params, evo_off, evo_len, n_fstate, n_istate, n_xin, valid,
    genomes, ep_genome, ep_sample, steps,
    rects, grid_origin, grid_shape, grid_base, cell_start, items,
    start, waypoints, region_geom, region_shape, region_outside, region_start, region_labels, n_phases,
    phase_on_near, lights, light_start, teammate, ir_rows, ir_offsets, seeds,
    rect_door, areas, dust_events, buttons, goal_radius, goal_on_doors,
    fixed, fnodes, flinks, fparams, frates, flut, f_nh, f_no,
    dist_cm, row_coef, avg_coef, ldist, lref, lstd, p,
    out_steps, out_status, out_final, out_min, out_coll, out_phase, ph_steps, ph_min, ph_valid, ph_invalid,
    out_clean, out_cross, out_doors, out_xy, traj, sens_log, leaf_log, world_log,
):  # fmt: skip
    """Run episodes e_lo to e_hi - 1, e = (genome ep_genome[e], sample ep_sample[e]), to their ends, the controller
    being the compiled program (`hevo.controller.program`) with the genome written at `evo_off` — or, when
    `fixed`, its quantised twin (hevo/controller/fixed_nb.py) fed the sensor values in Q12.

    `traj` (E_rec, steps, 3), `sens_log` (E_rec, steps, N_SENSORS), `leaf_log` (E_rec, steps: the active
    primitive's row) and `world_log` (E_rec, steps, 1 + 2 * dust slots: the doors open, the spots on the floor)
    record the first E_rec episodes.
    """
    root_arb = nodes[0, K_KIND] == KIND_ARBITRATOR
    root_slot = nodes[0, K_ISTATE]
    lag = int(p[P_TEAMMATE_LAG])
    jbot = p[P_JBOT] != 0.0
    jbot_sensors = p[P_JBOT_SENSORS] != 0.0
    ray_cos, ray_sin = ray_fan(p[P_IR_OPENING])
    sens_cos, sens_sin = directions(IR_ANGLES_DEG_ARR)
    cone_cos = np.cos(np.radians(p[P_LIGHT_CONE]))
    max_speed = p[P_MAX_SPEED]
    wheel_noise = p[P_WHEEL_NOISE]
    end_on_coll = p[P_END_ON_COLLISION] != 0.0
    dust_max = int(p[P_DUST_MAX])
    period = int(p[P_DUST_PERIOD])
    room_lag = int(p[P_ROOM_LAG])
    n_rec = traj.shape[0]
    max_cand = 1
    for c in range(cell_start.shape[0] - 1):
        max_cand = fmax(max_cand, cell_start[c + 1] - cell_start[c])

    for e in range(e_lo, e_hi):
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
        st = (fs, x_in)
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
        lamps, eyes = new_light_state(n_l)
        if jbot_sensors:
            draw_light_rows(rng, lref.shape[0], eyes)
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
        spots = np.zeros((fmax(dust_max, 1), 2))
        alive = np.zeros(fmax(dust_max, 1), dtype=np.bool_)
        has_dust = not np.isnan(dust_events[s, 0, 0])
        two_rooms = not np.isnan(areas[s, 0, 0])
        has_buttons = not np.isnan(buttons[s, 0, 0])
        next_event = 0
        room_ring = np.zeros((fmax(room_lag, 1), 10))
        n_room = 0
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
            if has_dust:
                next_event = drop_dust(dust_events, s, next_event, period, t, spots, alive, dust_max)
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
                s, x, y, cos_t, sin_t, rects, lo, hi, items, ray_cos, ray_sin, sens_cos, sens_sin, dist_cm,
                row_coef, avg_coef, ir_rows, ir_offsets, p, rng, vals, rays, near_buf, ir, rect_door, doors_open, 4,
            )  # fmt: skip
            light_sensors(
                lamps, eyes, t, x, y, th, cos_t, sin_t, lights, l0, n_l, ir, sv, rng, p, ldist, lref, lstd, cone_cos,
                jbot_sensors,
            )  # fmt: skip
            for k in range(4):
                sv[k] = ir[k]
            near, tx, ty, near_seen, near_lost = near_robot(
                t, x, y, tx, ty, near_seen, near_lost, trail, lag, p[P_NEAR_RANGE]
            )
            sv[6] = near
            if has_dust or has_buttons:
                room_sensors(x, y, th, spots, alive, buttons, s, p, sv, rng)
                if room_lag > 0:
                    lag_room(sv, room_ring, n_room % room_lag)
                    n_room += 1
            if t < traj.shape[1] and e < n_rec:
                for k in range(N_SENSORS):
                    sens_log[e, t, k] = sv[k]
                log_world(world_log, e, t, doors_open, spots, alive)
            # --- controller ---
            if fixed:
                for k in range(N_SENSORS):
                    xq[k] = np.int64(np.floor(sv[k] * 4096.0 + 0.5))
                leaf = fixed_step(fnodes, flinks, fparams, frates, flut, xq, fy, fz, fo, fu, fist, fny, fout, jbot)
                for k in range(3):
                    wheels[k] = fout[k] / 4096.0
                chosen = fist[root_slot] if root_arb else 0
            else:
                leaf = program_step(nodes, links, prm, st, ist, sv, wheels, jbot)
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
            vl, vr, vl_prev, vr_prev = wheel_speeds(
                wheels[0], wheels[1], nodes[leaf, K_DIRECT] != 0, vl_prev, vr_prev, wheel_noise, max_speed, rng
            )
            # the clean actuator: the nearest spot in reach goes, and the robot stops (JBotEvolver's, also when
            # it cleans; hevo 0.1's only when nothing is in reach); JBotEvolver's fails now and then
            if wheels[2] > 0.5 and (p[P_CLEAN_FAIL] <= 0.0 or uniform(rng) >= p[P_CLEAN_FAIL]):
                if clean_spot(x, y, spots, alive, p[P_CLEAN_REACH]):
                    n_clean += 1
                    if p[P_CLEAN_STOPS] != 0.0:
                        vl_prev = 0.0
                        vr_prev = 0.0
                else:
                    vl_prev = 0.0
                    vr_prev = 0.0
            skip = 0
            opened = False
            if nodes[leaf, K_PP] == PP_OFFLINE:  # push button: end result applied, clock advanced
                p0 = nodes[leaf, K_PARAM]
                if nodes[leaf, K_DIRECT] != 0:  # JBotEvolver's: closed doors only, from the room, timed after
                    beside = sv[IR_RIGHT] > 0.0 or sv[IR_LEFT] > 0.0
                    skip = fmax(int(prm[p0 + 2] if beside else prm[p0]) - 1, 0)
                    opened = door_timer == 0 and press_button(buttons, s, x, y, prm[p0 + 1], True)
                    if opened:
                        door_timer = int(p[P_DOOR_OPEN]) + 1 + skip
                else:  # hevo 0.1's: any press in reach (re)opens them
                    skip = fmax(int(prm[p0]) - 1, 0)
                    opened = press_button(buttons, s, x, y, prm[p0 + 1], False)
                    if opened:
                        door_timer = int(p[P_DOOR_OPEN]) + 1
                if opened:
                    n_doors += 1
                vl_prev = 0.0
                vr_prev = 0.0
            x, y, th = move(x, y, th, vl, vr, cos_t, sin_t)
            # --- collisions ---
            x, y, touched = collide(
                x, y, s, grid_origin, grid_shape, grid_base, cell_start, items, rects, rect_door, doors_open
            )
            if e < n_rec:
                for q in range(t, fmin(t + skip + 1, traj.shape[1])):
                    traj[e, q, 0] = x
                    traj[e, q, 1] = y
                    traj[e, q, 2] = th
                    if q > t:
                        leaf_log[e, q] = leaf
                        for k in range(N_SENSORS):
                            sens_log[e, q, k] = sv[k]
                        log_world(world_log, e, q, door_timer > 0, spots, alive)
            t += skip
            door_timer = fmax(door_timer - 1 - skip, 0)
            if two_rooms:
                room = room_of(areas, s, x, y)
                if room >= 0:
                    if last_room >= 0 and room != last_room:
                        n_cross += 1
                    last_room = room
            if lag > 0:
                trail[t % (lag + 1), 0] = x
                trail[t % (lag + 1), 1] = y
            # --- fitness bookkeeping and the sample's rules ---
            d = np.sqrt((x - gx) ** 2 + (y - gy) ** 2)
            dmin = fmin(dmin, d)
            ph_min[e, phase] = dmin
            if touched:
                n_coll += 1
            at_goal = (goal_radius[s] > 0.0 and d - ROBOT_RADIUS <= goal_radius[s]) or (opened and goal_on_doors[s])
            lab = region(region_geom, region_shape, region_outside, region_start, region_labels, s, x, y, phase * layer)
            ended, new_phase = sample_rules(
                touched, end_on_coll, at_goal, lab, near > 0.0, phase, n_ph, phase_on_near[s]
            )
            if ended != RUNNING:
                status = ended
                t_used = fmin(t + 1, steps)
                break
            if new_phase != phase:
                phase = new_phase
                gx = waypoints[s, phase, 0]
                gy = waypoints[s, phase, 1]
                dmin = np.sqrt((x - gx) ** 2 + (y - gy) ** 2)
                ph_min[e, phase] = dmin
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


CHUNKS_PER_THREAD = 16
_pool: tuple[int, ThreadPoolExecutor] | None = None  # (its thread count, the pool)


def run_parallel(n_e: int, *args) -> None:
    """`run_episodes` over all n_e episodes, in chunks spread over numba's thread count of Python threads.

    The compiled call releases the GIL, so the threads run in parallel.  This is not `prange`: numba's parfor
    passes copy and re-analyse the loop's whole body several times, and with every step function inlined into it
    they took about 80 % of a 10-minute cold compile (docs/simulator.md, "Speed").  An episode's result does not
    depend on its chunk or thread (its noise is seeded by its sample), and chunks handed out as threads come free
    leave no tail of long episodes on one thread."""
    global _pool
    threads = nb.get_num_threads()
    if threads == 1 or n_e < 2:
        run_episodes(0, n_e, *args)
        return
    if _pool is None or _pool[0] != threads:
        if _pool is not None:  # the thread count changed: let the old pool's idle threads go
            _pool[1].shutdown(wait=False)
        _pool = (threads, ThreadPoolExecutor(max_workers=threads, thread_name_prefix="hevo-sim"))
    size = max(1, -(-n_e // (threads * CHUNKS_PER_THREAD)))
    futures = [_pool[1].submit(run_episodes, lo, min(lo + size, n_e), *args) for lo in range(0, n_e, size)]
    for f in futures:
        f.result()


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
    world = np.full((n_rec, t_rec, 1 + 2 * max(int(params.dust_max), 1)), np.nan)
    prog = program
    if fixed is not None:
        if fixed.nodes.shape[0] != prog.size:
            raise ValueError("the fixed-point program is not the quantised twin of `program`")
        farr = fixed_arrays(fixed)
        f_nh, f_no = max(fixed.n_hidden, 1), max(fixed.n_out, 1)
    else:
        farr = (np.zeros((1, 13), np.int64), *(np.zeros(1, np.int64) for _ in range(4)))
        f_nh = f_no = 1
    run_parallel(
        n_e,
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
        tab.distances_cm, tab.row_coef, tab.avg_coef, ltab.distances_cm, ltab.ref, ltab.std, params.to_array(),
        out.steps, out.status, out.final_dist, out.min_dist, out.collisions, out.phase, out.phase_steps,
        out.phase_min_dist, out.phase_valid, out.phase_invalid, out.cleaned, out.crossings, out.doors_opened,
        out.final_xy, traj, sens, leaves, world,
    )  # fmt: skip
    if n_rec:
        for e in range(n_rec):
            leaves[e, out.steps[e] :] = -1
    return out, (Recording(traj, sens, leaves, world) if n_rec else None)
