"""hevo beside JBotEvolver d9539d0, the code the paper ran: the same genome in the same maze sample, step by step.

    tools/jbotevolver/build.sh CHECKOUT /tmp/jbot            # once: JBotEvolver with the wheel noise compiled out
    python tools/jbot_compare.py --jbot /tmp/jbot            # the comparison table
    python tools/jbot_compare.py --jbot /tmp/jbot --write    # and JBotEvolver's side to tests/data (the test's)
    python tools/jbot_compare.py --jbot /tmp/jbot --part rooms   # only the two-rooms sensors (seconds)
    python tools/jbot_compare.py --jbot /tmp/jbot --part arena   # only the two-rooms walls (seconds)

Both sides run without noise (JBotEvolver's `noiseenabled=0`, `offsetnoise=0`, its wheel noise compiled out;
hevo's `ir_noise` and `wheel_noise` off) and without randomised starts or cell sizes, hevo's IR sensors reading
the reference rows JBotEvolver's drew (and its light sensors the rows JBotEvolver's drew, through the choice of
the sample's noise seed).  The genomes: the evolved primitives of examples/rescue-fig4, each in every maze of
its task; and, for the light sensors, four seeded random networks biased to drive forward (strong weights on
the light inputs) in the four light configurations of the double T-maze (docs/simulator.md, "Checked side by
side with JBotEvolver").
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "jbotevolver-d9539d0.npz"
ROOMS_DATA = ROOT / "tests" / "data" / "jbotevolver-rooms-d9539d0.npz"
ARENA_DATA = ROOT / "tests" / "data" / "jbotevolver-arena-d9539d0.npz"
IR = ["ir_front_right", "ir_right", "ir_left", "ir_front_left"]
LIGHT_SENSOR = """,EpuckLightSensor=(classname=simulation.robot.sensors.EpuckLightSensor,id=2,numbersensors=2,\
orientation=0,angle=45,range=0.1,fixedvalue=15)"""
LIGHT_INPUT = ",EpuckLightNNInput=(classname=evolutionaryrobotics.neuralnetworks.inputs.EpuckLightNNInput,id=2)"
# JBotEvolver's configuration of the paper's primitives (conf_examples/left_primitive.conf at eb1d9fc), noise off
CONF = """\
--robots classname=simulation.robot.Epuck,numberofrobots=1,orientation=90,radius=0.0375,distancewheels=0.053,\
sensors=(EpuckIRSensor=(classname=simulation.robot.sensors.EpuckIRSensor,id=1,angle=70,numberofsensors=4,\
offsetnoise=0,fixedsensor=1,numberofrays=7,randomizedreferences=0,cutoffangle=45,noiseenabled=0){light_sensor}),\
actuators=(TwoWheelActuator=(classname=simulation.robot.actuators.TwoWheelActuator,id=1,maxspeed=0.1))
--controllers classname=evolutionaryrobotics.neuralnetworks.NeuralNetworkController,\
network=(classname=evolutionaryrobotics.neuralnetworks.CTRNNMultilayer,hiddennodes={hidden},\
inputs=(EpuckIRNNInput=(classname=evolutionaryrobotics.neuralnetworks.inputs.EpuckIRNNInput,id=1){light_input}),\
outputs=(TwoWheelNNOutput=(classname=evolutionaryrobotics.neuralnetworks.outputs.TwoWheelNNOutput,id=1)))
--evaluation classname=evolutionaryrobotics.evaluationfunctions.TMazeEvaluationFunction,maxsteps={steps},\
dieonforbidden=1
--environment classname=simulation.environment.TMazeEnvironment,mazename={maze},numberofmazes={n},\
numberofdifferentsamples={paths},teleport=1,forbiddenarea=4,steps={steps},mirror={mirror},randomizeorientation=0,\
randomizex=0,randomizey=0,widthchange=0
--population classname=evolutionaryrobotics.populations.MuLambdaPopulation
"""
# Fig. 6's hybrid controller (conf_examples/solve_maze_preprogrammed.conf at d9539d0): an arbitrator network over
# JBotEvolver's corridor and turn behaviours, the turns locking
HYBRID = """--controllers classname=evolutionaryrobotics.neuralnetworks.BehaviorController,\
network=(classname=evolutionaryrobotics.neuralnetworks.CTRNNMultilayer,hiddennodes={hidden},\
inputs=(EpuckIRNNInput=(classname=evolutionaryrobotics.neuralnetworks.inputs.EpuckIRNNInput,id=1){light_input}),\
outputs=(SimpleNNOutput=(classname=evolutionaryrobotics.neuralnetworks.outputs.SimpleNNOutput,numberofoutputs=3))),\
subcontrollers=(corridor=(classname=simulation.robot.behaviors.MoveForwardBehavior),\
left=(classname=simulation.robot.behaviors.TurnLeftBehavior,lock=1),\
right=(classname=simulation.robot.behaviors.TurnRightBehavior,lock=1))
"""
# the authors' two-rooms sensors (conf_examples/go_to_button_primitive.conf and forage_primitive.conf at d9539d0),
# in TwoRoomsEnvironment with a fixed corridor width, so the buttons are at (-0.15, -0.25) and (0.15, 0.25)
ROOMS_CONF = """\
--robots classname=simulation.robot.Epuck,numberofrobots=1,orientation=90,radius=0.0375,distancewheels=0.053,\
sensors=(WallButtonSensor=(classname=simulation.robot.sensors.WallButtonSensor,id=2,angle=120,numbersensors=2,\
range=1,lagbuffer=2),PreySensor=(classname=simulation.robot.sensors.PreySensor,id=3,numbersensors=8,orientation=0,\
angle=90,range=0.3,lagbuffer=2)),actuators=(TwoWheelActuator=(classname=simulation.robot.actuators.TwoWheelActuator,\
id=1,maxspeed=0.1))
--controllers network=(classname=CTRNNMultilayer,hiddennodes=5,inputs=(WallButtonNNInput=(classname=LightTypeNNInput,\
id=2),PreyNNInput=(classname=LightTypeNNInput,id=3)),outputs=(TwoWheelNNOutput=(classname=TwoWheelNNOutput,id=1))),\
classname=NeuralNetworkController
--evaluation classname=TwoRoomsEvaluationFunction,punishcollision=0,rewardstepsalive=0,maxnumberofsteps=3000
--environment steps=3000,classname=simulation.environment.TwoRoomsEnvironment,forbiddenarea=4,bothrooms=0,usedoors=1,\
maxpreys=5,teleportopendoor=0,randomizesplitratio=0,splitratio=1,corridorwidth=0.3
--population classname=MuLambdaPopulation
"""
ROOM_BUTTONS = np.array([(-0.15, -0.25), (0.15, 0.25)])
# task: JBotEvolver's maze file stem, how many files, paths per file (a sample k is path k % paths of file
# k // paths), mirrored, the light sensors
CASES = {
    "turn-left": ("leftturn", 10, 1, 0, False),
    "turn-right": ("leftturn", 10, 1, 1, False),
    "follow-wall": ("corridor", 4, 1, 0, False),
    "solve-maze": ("tmaze", 1, 4, 0, True),
    "hybrid": ("tmaze", 1, 4, 0, True),  # examples/tmaze-fig6's arbitrator over its preprogrammed behaviours
}


def samples(task: str) -> int:
    return CASES[task][1] * CASES[task][2]


def light_genomes(n: int = 4, hidden: int = 3) -> list[np.ndarray]:
    """Networks of 4 IR + 2 light inputs that drive forward (output biases 2.5) and swerve on the lights
    (weights of +-8 from the light inputs): they pass the T-maze's lights, so the light sensors are exercised."""
    rng = np.random.default_rng(5)
    out = []
    for _ in range(n):
        g = rng.normal(0.0, 1.0, (6 + 1) * hidden + hidden * hidden + (hidden + 1) * 2 + hidden)
        g[-2:] = 2.5
        for i in range(hidden):
            g[i * 6 + 4], g[i * 6 + 5] = 8 * rng.choice([-1, 1]), 8 * rng.choice([-1, 1])
        out.append(g)
    return out


def hybrid_genomes(hidden: int = 10) -> list[np.ndarray]:
    """Arbitrator networks of 4 IR + 2 light inputs and 3 outputs (corridor, left, right): the hybrid T-maze's
    evolved one (examples/tmaze-hybrid, evolved with hevo 0.1's behaviours: here it drives JBotEvolver's through
    the maze, turning at the junctions) and two seeded random ones (one turns in place, one drives and turns)."""
    trained = json.loads((ROOT / "examples" / "tmaze-hybrid" / "trained" / "solve-maze.json").read_text())
    rng = np.random.default_rng(11)
    rand = [rng.normal(0.0, 3.0, (6 + 1) * hidden + hidden * hidden + (hidden + 1) * 3 + hidden) for _ in range(3)]
    return [np.array(trained["genome"]), rand[0], rand[1]]


def light_seed(rows) -> int:
    """A noise seed whose episode stream draws these light-table rows for the two light sensors
    (hevo.sim.light.draw_light_rows; noise off, nothing else of the episode depends on the seed)."""
    from hevo.sim.light import ROW, draw_light_rows, new_light_state
    from hevo.sim.tables import default_light_table

    n_rows, (_, eyes) = default_light_table().ref.shape[0], new_light_state(0)
    for seed in range(1, 10_000):
        draw_light_rows(np.array([seed], dtype=np.uint64), n_rows, eyes)
        if [int(r) for r in eyes[:, ROW]] == list(rows):
            return seed
    raise RuntimeError(f"no seed draws light rows {rows}")


class Midpoints:
    """A generator that draws the middle of every range: a task's sample with no randomisation at all."""

    def uniform(self, low=0.0, high=1.0, size=None):
        return (low + high) / 2 if size is None else np.full(size, (low + high) / 2)

    def integers(self, low, high=None, size=None):
        return 0 if size is None else np.zeros(size, dtype=np.int64)

    def choice(self, a, size=None):
        return a[0] if size is None else np.full(size, a[0])


def hevo_episode(task: str, maze: int, genome: np.ndarray, rows, hidden: int, steps: int, light_rows=None) -> dict:
    """hevo's run of JBotEvolver's sample `maze` (see CASES): poses (T, 3) after each step, IR readings (T, 4),
    light readings (T, 2), steps, status and fitness."""
    from hevo.config import NodeConfig
    from hevo.evaluate import Subject
    from hevo.pipeline import Resolver
    from hevo.sim.kernel import simulate
    from hevo.sim.world import SampleBuilder
    from hevo.tree import load_tree

    lights = CASES[task][4]
    inputs = IR + (["light_left", "light_right"] if lights else [])
    if task == "hybrid":
        sub = Resolver(load_tree(ROOT / "examples" / "tmaze-fig6" / "tree.yaml")).subject("solve-maze")
    else:
        node = NodeConfig.model_validate({"name": "side", "task": task, "inputs": inputs, "hidden": hidden,
                                          "steps": steps, "evolution": {"samples": 1}})  # fmt: skip
        sub = Subject.primitive(node)
    paths = CASES[task][2]
    cfg = [k for k, c in enumerate(sub.task.configs) if c.path < paths][maze]
    b = SampleBuilder()
    sub.task._add(b, Midpoints(), cfg, 4)
    batch = b.build()
    batch.ir_rows[0], batch.ir_offsets[0] = rows, 0.0
    if lights:
        batch.seeds[0] = light_seed(light_rows)
    params = replace(sub.task.sim_params(), ir_noise=False, wheel_noise=0.0)
    out, rec = simulate(np.asarray(genome)[None], batch, program=sub.program, steps=steps, params=params, record=1)
    n = int(out.steps[0])
    return {"poses": rec.poses[0, :n], "ir": rec.sensors[0, :n, :4], "light": rec.sensors[0, :n, 4:6], "steps": n,
            "status": int(out.status[0]), "fitness": float(sub.task.fitness(out, batch, steps)[0]),
            "leaves": rec.leaves[0, :n]}  # fmt: skip


def jbot_episode(jbot: Path, task: str, maze: int, genome: np.ndarray, hidden: int, steps: int) -> dict:
    stem, n, paths, mirror, lights = CASES[task]
    with tempfile.TemporaryDirectory() as d:
        conf, gfile = Path(d) / "side.conf", Path(d) / "genome.txt"
        extra = {"light_sensor": LIGHT_SENSOR, "light_input": LIGHT_INPUT} if lights else {}
        text = CONF.format(hidden=hidden, steps=steps, maze=stem, n=n, paths=paths, mirror=mirror,
                           **{"light_sensor": "", "light_input": "", **extra})  # fmt: skip
        if task == "hybrid":  # the arbitrator's controller line instead of the primitive's
            lines = text.splitlines(keepends=True)
            start = next(i for i, ln in enumerate(lines) if ln.startswith("--controllers"))
            end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("--"))
            text = "".join(lines[:start]) + HYBRID.format(hidden=hidden, **extra) + "".join(lines[end:])
        conf.write_text(text)
        gfile.write_text(",".join(repr(float(v)) for v in genome))
        cp = (jbot / "classpath.txt").read_text().strip()
        res = subprocess.run(["java", "-cp", cp, "SideBySide", str(conf), str(maze), str(gfile)], cwd=jbot,
                             capture_output=True, text=True, timeout=120, check=True)  # fmt: skip
    lines = res.stdout.splitlines()
    rows = [int(v) for v in lines[0].split()[1:]]
    light_rows = [int(v) for v in lines[1].split()[1:]]
    table = np.array([[float(v) for v in ln.split()] for ln in lines[3:] if ln[:1].isdigit()])
    return {"rows": np.array(rows), "light_rows": np.array(light_rows), "poses": table[:, 1:4], "ir": table[:, 4:8],
            "light": table[:, 8:10], "steps": len(table), "fitness": float(table[-1, -1])}  # fmt: skip


def compare(h: dict, j: dict) -> dict:
    m = min(h["steps"], j["steps"])
    dth = np.angle(np.exp(1j * (h["poses"][:m, 2] - j["poses"][:m, 2])))
    return {"steps": (h["steps"], j["steps"]), "fitness": (h["fitness"], j["fitness"]),
            "pos": float(np.abs(h["poses"][:m, :2] - j["poses"][:m, :2]).max()), "heading": float(np.abs(dth).max()),
            "ir": float(np.abs(h["ir"][:m] - j["ir"][:m]).max()),
            "light": float(np.abs(h["light"][:m] - j["light"][:m]).max())}  # fmt: skip


def room_poses(seed: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """Five dust spots and the robot's poses among them: 600 anywhere in reach of the spots and the buttons,
    and 60 west of the right button facing about west, where JBotEvolver's single wrap of the angle blinds the
    right button sensor (`jbot_button_wraps`)."""
    rng = np.random.default_rng(seed)
    spots = rng.uniform(-0.5, 0.5, (5, 2))
    anywhere = np.c_[rng.uniform(-0.7, 0.7, (600, 2)), rng.uniform(-np.pi, np.pi, 600)]
    phi = -np.pi + rng.uniform(0.0, 0.5, 60)  # the direction from the robot to the button, just past west
    d = rng.uniform(0.1, 0.9, 60)
    th = rng.uniform(np.pi - 0.6, np.pi, 60)
    b = ROOM_BUTTONS[1]
    west = np.c_[b[0] - d * np.cos(phi), b[1] - d * np.sin(phi), th]
    return spots, np.r_[anywhere, west]


def jbot_button_wraps(poses: np.ndarray, buttons: np.ndarray) -> np.ndarray:
    """(poses, 2 sensors, buttons): where JBotEvolver's angle off a button sensor's axis is not the true one.
    GeometricCalculator.getGeometricInfoBetween takes axis + heading - direction (the sensor at 30 or 330
    degrees, the heading in [-pi, pi], the direction from atan2) and wraps it into [-pi, pi] once, so a value
    beyond 3 pi stays out of the cone whatever the true angle."""
    th = np.angle(np.exp(1j * poses[:, 2]))
    phi = np.arctan2(buttons[None, :, 1] - poses[:, 1, None], buttons[None, :, 0] - poses[:, 0, None])
    axes = np.radians([30.0, 330.0])
    raw = axes[None, :, None] + th[:, None, None] - phi[:, None, :]
    return raw > 3 * np.pi


def jbot_room_sensors(jbot: Path, spots: np.ndarray, poses: np.ndarray) -> dict:
    """JBotEvolver's readings at `poses`: `now` (N, 10) as computed there, `read` (N, 10) through the lag."""
    with tempfile.TemporaryDirectory() as d:
        conf, cases = Path(d) / "rooms.conf", Path(d) / "cases.txt"
        conf.write_text(ROOMS_CONF)
        cases.write_text("".join(f"prey {float(x)!r} {float(y)!r}\n" for x, y in spots)
                         + "".join(f"pose {float(x)!r} {float(y)!r} {float(t)!r}\n" for x, y, t in poses))  # fmt: skip
        cp = (jbot / "classpath.txt").read_text().strip()
        res = subprocess.run(["java", "-cp", cp, "RoomSensors", str(conf), str(cases)], cwd=jbot,
                             capture_output=True, text=True, timeout=120, check=True)  # fmt: skip
    rows = [ln.split() for ln in res.stdout.splitlines()]
    buttons = np.array([[float(v) for v in r[1:]] for r in rows if r[0] == "button"])
    if not np.allclose(buttons, ROOM_BUTTONS):
        raise RuntimeError(f"TwoRoomsEnvironment put its buttons at {buttons.tolist()}")
    now = np.array([[float(v) for v in r[1:]] for r in rows if r[0] == "now"])
    read = np.array([[float(v) for v in r[1:]] for r in rows if r[0] == "read"])
    return {"now": now, "read": read}


def hevo_room_sensors(spots: np.ndarray, poses: np.ndarray) -> dict:
    """hevo's dust and button readings at `poses` under Fig. 8's Move to Button parameters (examples/cleaning-fig8,
    noise off): `now` (N, 10) and `read` (N, 10), the values the network gets through the lag."""
    from hevo.pipeline import Resolver
    from hevo.sim.sensors import BUTTON0, DUST0, lag_room, room_sensors
    from hevo.sim.world import SENSORS
    from hevo.tree import load_tree

    task = Resolver(load_tree(ROOT / "examples" / "cleaning-fig8" / "tree.yaml")).subject("move-to-button").task
    p = replace(task.sim_params(), room_noise=0.0, room_gain_noise=0.0)
    arr = p.to_array()
    alive = np.ones(len(spots), dtype=np.bool_)
    sv = np.zeros(len(SENSORS))
    ring = np.zeros((p.room_lag, 10))
    rng = np.array([1], dtype=np.uint64)
    now, read = np.zeros((len(poses), 10)), np.zeros((len(poses), 10))
    for i, (x, y, th) in enumerate(poses):
        room_sensors(x, y, th, spots, alive, ROOM_BUTTONS[None], 0, arr, sv, rng)
        now[i] = sv[DUST0 : BUTTON0 + 2]
        lag_room(sv, ring, i % p.room_lag)
        read[i] = sv[DUST0 : BUTTON0 + 2]
    return {"now": now, "read": read}


ARENAS = ((0.8, 0.4), (1.0, 0.5), (1.2, 0.6), (0.93, 0.47))  # room side, doors' walls apart (m)


def jbot_walls(jbot: Path, side: float, lc: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """TwoRoomsEnvironment's walls for one square room side and corridor: rects (x0, y0, x1, y1), door flags and
    the buttons' centres."""
    conf = ROOMS_CONF.replace("corridorwidth=0.3", f"corridorwidth={lc!r},arenawidth={side!r},arenaheight={side!r}")
    with tempfile.TemporaryDirectory() as d:
        (Path(d) / "rooms.conf").write_text(conf)
        (Path(d) / "cases.txt").write_text("")
        cp = (jbot / "classpath.txt").read_text().strip()
        res = subprocess.run(["java", "-cp", cp, "RoomSensors", "rooms.conf", "cases.txt"], cwd=d,
                             capture_output=True, text=True, timeout=120, check=True)  # fmt: skip
    rows = [ln.split() for ln in res.stdout.splitlines()]
    walls = np.array([[float(v) for v in r[1:]] for r in rows if r[0] == "wall"])
    x, y, w, h, door = walls.T
    rects = np.c_[x - w / 2, y - h / 2, x + w / 2, y + h / 2]
    buttons = np.array([[float(v) for v in r[1:]] for r in rows if r[0] == "button"])
    return rects, door > 0, buttons


def occupancy(rects: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """(len(ys), len(xs)): which grid points lie inside a rect."""
    inside = np.zeros((len(ys), len(xs)), dtype=bool)
    for x0, y0, x1, y1 in rects:
        inside[np.ix_((ys >= y0) & (ys <= y1), (xs >= x0) & (xs <= x1))] = True
    return inside


def arena_difference(jbot: tuple, hevo_arena, step: float = 0.002) -> dict:
    """Walls and doors of the two arenas on a `step` grid, over every point within 4.5 cm of the free space (the
    rooms, the corridor and its doors; the walls' far sides are out of every sensor's sight)."""
    j_rects, j_door, j_buttons = jbot
    h_rects, h_door = np.array(hevo_arena.rects), np.array(hevo_arena.doors)
    lo, hi = j_rects[:, :2].min(axis=0) - 0.1, j_rects[:, 2:].max(axis=0) + 0.1
    xs, ys = np.arange(lo[0], hi[0], step), np.arange(lo[1], hi[1], step)
    free = [*hevo_arena.rooms, *h_rects[h_door], (h_rects[h_door][:, 0].min(), -0.1, h_rects[h_door][:, 2].max(), 0.1)]
    m = 0.045
    near = occupancy(np.array([(a - m, b - m, c + m, d + m) for a, b, c, d in free]), xs, ys)
    walls = occupancy(j_rects[~j_door], xs, ys) != occupancy(h_rects[~h_door], xs, ys)
    doors = occupancy(j_rects[j_door], xs, ys) != occupancy(h_rects[h_door], xs, ys)
    return {"points": int(near.sum()), "walls": int((walls & near).sum()), "doors": int((doors & near).sum()),
            "buttons": float(np.abs(j_buttons - hevo_arena.buttons).max())}  # fmt: skip


def arena(jbot: Path, write: bool) -> None:
    from hevo.tasks.rooms import jbot_arena

    saved = {}
    for side, lc in ARENAS:
        walls = jbot_walls(jbot, side, lc)
        saved.update({f"{side}/{lc}/rects": walls[0], f"{side}/{lc}/door": walls[1], f"{side}/{lc}/buttons": walls[2]})
        d = arena_difference(walls, jbot_arena(side, lc))
        print(f"two-rooms arena, side {side} m, doors' walls {lc} m apart: of {d['points']} grid points (2 mm) "
              f"near the free space, {d['walls']} differ in walls, {d['doors']} in doors; buttons max |d| "
              f"{d['buttons']:.1e}")  # fmt: skip
    if write:
        np.savez_compressed(ARENA_DATA, **saved)
        print(f"wrote {ARENA_DATA.relative_to(ROOT)}")


def rooms(jbot: Path, write: bool) -> None:
    spots, poses = room_poses()
    j = jbot_room_sensors(jbot, spots, poses)
    h = hevo_room_sensors(spots, poses)
    wraps = jbot_button_wraps(poses, ROOM_BUTTONS).any(axis=2)
    dust = np.abs(h["now"][:, :8] - j["now"][:, :8])
    button = np.abs(h["now"][:, 8:] - j["now"][:, 8:])
    lagged = np.abs(h["read"] - j["read"])[2:][~wraps[:-2].any(axis=1)]
    print(f"two rooms, {len(poses)} poses: dust readings max |hevo - JBotEvolver| {dust.max():.1e} "
          f"({int((j['now'][:, :8] > 0).sum())} non-zero); button readings {button[~wraps].max():.1e} where "
          f"JBotEvolver's angle is the true one ({int((j['now'][:, 8:] > 0).sum())} non-zero), "
          f"{int((button[wraps] > 1e-6).sum())} of {int(wraps.sum())} differing where it wraps wrongly; "
          f"read through the lag: max |d| {lagged.max():.1e}")  # fmt: skip
    if write:
        np.savez_compressed(ROOMS_DATA, spots=spots, poses=poses, now=j["now"], read=j["read"])
        print(f"wrote {ROOMS_DATA.relative_to(ROOT)}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jbot", type=Path, required=True, help="the directory tools/jbotevolver/build.sh built")
    ap.add_argument("--write", action="store_true", help="save JBotEvolver's side to tests/data")
    ap.add_argument("--part", choices=("all", "mazes", "rooms", "arena"), default="all")
    args = ap.parse_args()
    if args.part in ("all", "arena"):
        arena(args.jbot, args.write)
    if args.part in ("all", "rooms"):
        rooms(args.jbot, args.write)
    if args.part in ("rooms", "arena"):
        return 0
    saved: dict[str, np.ndarray] = {}
    exact = total = 0
    for task in CASES:
        if task == "hybrid":
            genomes, hidden, steps = hybrid_genomes(), 10, 1000
        elif CASES[task][4]:
            genomes, hidden, steps = light_genomes(), 3, 1000
        else:
            trained = json.loads((ROOT / "examples" / "rescue-fig4" / "trained" / f"{task}.json").read_text())
            genomes, hidden, steps = [np.array(trained["genome"])], int(trained["layout"][1]), 300
        for gi, genome in enumerate(genomes):
            for maze in range(samples(task)):
                j = jbot_episode(args.jbot, task, maze, genome, hidden, steps)
                h = hevo_episode(task, maze, genome, j["rows"], hidden, steps, j["light_rows"])
                c = compare(h, j)
                total += 1
                exact += c["pos"] < 2e-6
                print(f"{task:11s} genome {gi} sample {maze}: steps {c['steps'][0]:3d} / {c['steps'][1]:3d}, fitness "
                      f"{c['fitness'][0]:.4f} / {c['fitness'][1]:.4f}, max |d position| {c['pos']:.1e} m, "
                      f"|d heading| {c['heading']:.1e}, |d IR| {c['ir']:.1e}, |d light| {c['light']:.1e}  "
                      "(hevo / JBotEvolver)")  # fmt: skip
                key = f"{task}/{gi}/{maze}"
                saved.update({f"{key}/genome": genome, f"{key}/rows": j["rows"], f"{key}/light_rows": j["light_rows"],
                              f"{key}/poses": j["poses"], f"{key}/ir": j["ir"], f"{key}/light": j["light"],
                              f"{key}/fitness": np.float64(j["fitness"]), f"{key}/hidden": np.int64(hidden),
                              f"{key}/steps": np.int64(steps)})  # fmt: skip
    print(f"{exact} of {total} episodes agree to the printed 1e-6 m at every step")
    if args.write:
        np.savez_compressed(DATA, **saved)
        print(f"wrote {DATA.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
