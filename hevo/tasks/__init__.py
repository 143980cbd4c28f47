"""Tasks: an environment (how samples are randomised), a fitness function, and a *solved* predicate.

Each task has environment *configurations* (a maze path, a light combination ...): training sample k uses
configuration k mod n, and post-evaluation runs N samples of every configuration (paper §4).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from hevo.sim.outcomes import Outcomes
from hevo.sim.params import SimParams
from hevo.sim.tables import IRTable, default_ir_table
from hevo.sim.world import COLLIDED, REACHED_GOAL, SampleBatch, SampleBuilder
from hevo.tasks.fitness import f_exit_room, f_maze, f_monolithic, f_two_rooms, path_progress
from hevo.tasks.maze import add_maze_sample, load_maze, maze_configs, turns_beside_straight_way
from hevo.tasks.rescue import PHASES, add_rescue_sample
from hevo.tasks.room import add_room_sample
from hevo.tasks.rooms import DUST_MARGIN, JBOT_DUST_MARGIN, JBOT_START_MARGIN, PATTERNS, add_rooms_sample


def _ordered(v: list[float]) -> list[float]:
    if v[0] > v[1]:
        raise ValueError(f"expected [low, high] with low <= high, got {v}")
    if max(abs(v[0]), abs(v[1])) > 100.0:
        raise ValueError(f"expected metres within 100 m, got {v}")
    return v


def _positive(v: list[float]) -> list[float]:
    if v[0] <= 0.0:
        raise ValueError(f"expected sizes above 0 m, got {v}")
    return v


# [low, high] in metres, drawn uniformly per sample
Range = Annotated[list[float], Field(min_length=2, max_length=2), AfterValidator(_ordered)]
SizeRange = Annotated[Range, AfterValidator(_positive)]

# What each `rules` value sets in the simulator.  JBotEvolver's: its EpuckIRSensor and EpuckLightSensor
# (SimParams.jbot_sensors), the light sensors' cone of +-22.5 deg (the configs' `angle=45`, halved by
# LightTypeSensor at the paper's commit d9539d0; later versions compare the whole angle: measured side by side,
# tools/jbot_compare.py), the dust and button sensors' cones of +-45 and +-60 deg (PreySensor `angle=90`,
# WallButtonSensor `angle=120`, halved by LightTypeSensor), whose readings lag 2 cycles (`lagbuffer=2`) and
# carry LightTypeSensor's added noise (sd 0.01) and ConeTypeSensor's multiplied one (sd 0.05)
# (conf_examples go_to_button_primitive, forage_primitive at eb1d9fc); the clean actuator as PreyPickerActuator
# (d9539d0): an activation fails with probability 0.05 and otherwise stops the robot, cleaning or not.
# hevo 0.1: SimParams' defaults.
RULES: dict[str, dict[str, object]] = {
    "jbotevolver": {
        "jbot_sensors": True,
        "light_cone_deg": 22.5,
        "dust_cone_deg": 45.0,
        "button_cone_deg": 60.0,
        "room_lag": 2,
        "room_noise": 0.01,
        "room_gain_noise": 0.05,
        "clean_fail": 0.05,
        "clean_stops": True,
    },
    "hevo-0.1": {},
}


def ir_rows_drawn(rules: str, table: IRTable) -> int:
    """How many of the IR table's reference rows a sample's sensors draw from: JBotEvolver's configs take the
    rows of one robot (`fixedsensor=1, randomizedreferences=0`: e-puck 2419, the table's first), hevo 0.1 any."""
    names = table.names
    if rules == "hevo-0.1":
        return len(names)
    robot = names[0].split("/")[0]
    return sum(n.split("/")[0] == robot for n in names)


class Options(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)

    # the paper ends a sample at the robot's first contact with a wall or an obstacle (§5.2, §7.1), as
    # JBotEvolver's evaluation functions do; off only for experiments
    end_on_collision: bool = True
    # the simulation's rules: JBotEvolver's e-puck sensors as its code ran them (docs/simulator.md, "Deviations
    # from JBotEvolver"), or hevo 0.1's model, which the results shipped before them were evolved with
    rules: Literal["jbotevolver", "hevo-0.1"] = "jbotevolver"

    # options added after results were evolved whose default is the task as it was: left out of a node's digest
    # while at their default, so those results stay valid
    digest_omits_default: ClassVar[tuple[str, ...]] = ()
    # options whose default is the rule the paper and JBotEvolver ran: a node that sets one otherwise deviates
    # from them, and the reproduction report lists it (tools/reproduce.py)
    faithful: ClassVar[tuple[str, ...]] = ("end_on_collision", "rules")
    # bumped when a rule of `rules: jbotevolver` changes for this task, so its results evolved before are stale:
    # 2 = goal and forbidden squares in the middle of their cells (hevo.tasks.maze.middle_squares);
    # 3 = the turns start facing up the maze (JBotEvolver's orientation=90, not along the path), and Return to
    # Room's start on the arm's centre line, never nearer its dead end (TMazeEnvironment);
    # +1 (MazeOpts 3, turns 4, Return to Room 4, the rescue's maze 3) = f_maze scored along the maze path, as
    # TMazeEvaluationFunction scored it (hevo.tasks.fitness.path_progress), found running JBotEvolver beside hevo
    rules_revision: ClassVar[int] = 1

    def deviations(self) -> dict[str, object]:
        """The faithful options this node sets otherwise, with their values."""
        fields = type(self).model_fields
        return {k: getattr(self, k) for k in self.faithful if k in fields and getattr(self, k) != fields[k].default}

    def digest_dump(self) -> dict:
        d = self.model_dump()
        for k in self.digest_omits_default:
            if getattr(self, k) == type(self).model_fields[k].default:
                d.pop(k)
        if d["rules"] == "hevo-0.1":  # the rules of every result evolved before the option existed
            d.pop("rules")
        elif self.rules_revision > 1:
            d["rules_revision"] = self.rules_revision
        return d


class Task:
    """Base: subclasses set `name`, `Opts`, `default_steps` and build samples."""

    name: ClassVar[str]
    Opts: ClassVar[type[Options]]
    default_steps: ClassVar[int]
    phases: ClassVar[tuple[str, ...]] = ()  # named phases of a sequential task (derived fitness)
    milestones: ClassVar[tuple[str, ...]] = ()  # what ending a sample past phase 1, 2, ... means (post-evaluation)
    select_by: ClassVar[str] = "solve_rate"  # how post-evaluation picks a node's best run (or "fitness")
    in_pymunk: ClassVar[bool] = True  # the virtual e-puck's world models this arena (hevo.robot.virtual)

    def __init__(self, options: Options | None = None, ir_table: IRTable | None = None):
        self.opts = options if options is not None else self.Opts()
        self.ir_table = ir_table if ir_table is not None else default_ir_table()  # what the IR sensors read

    @property
    def n_configs(self) -> int:
        return 1

    @property
    def train_configs(self) -> list[int]:
        """Configurations that evolution cycles through (sample k uses train_configs[k mod n])."""
        return list(range(self.n_configs))

    @property
    def posteval_configs(self) -> list[int]:
        return list(range(self.n_configs))

    def sim_params(self) -> SimParams:
        return SimParams(end_on_collision=self.opts.end_on_collision, **RULES[self.opts.rules])

    def samples(self, seeds: Sequence[np.random.SeedSequence], cfgs: Sequence[int]) -> SampleBatch:
        b = SampleBuilder()
        n_rows = ir_rows_drawn(self.opts.rules, self.ir_table)
        for ss, cfg in zip(seeds, cfgs, strict=True):
            self._add(b, np.random.default_rng(ss), int(cfg), n_rows)
        return b.build()

    def _add(self, b: SampleBuilder, rng: np.random.Generator, cfg: int, n_rows: int) -> None:
        raise NotImplementedError

    def fitness(self, out: Outcomes, batch: SampleBatch, max_steps: int) -> np.ndarray:
        raise NotImplementedError

    def solved(self, out: Outcomes) -> np.ndarray:
        return out.status == REACHED_GOAL


class MazeOpts(Options):
    mazes: list[str]
    rules_revision: ClassVar[int] = 3


class _MazeFitness:
    """f_maze: under JBotEvolver's rules scored along the sample's maze path (`SampleBatch.path`), as its
    TMazeEvaluationFunction scored it; under hevo 0.1's by the straight distance to the destination."""

    opts: Options

    def fitness(self, out: Outcomes, batch: SampleBatch, max_steps: int) -> np.ndarray:
        jbot = self.opts.rules == "jbotevolver"
        progress = path_progress(out.final_xy, batch.path[out.sample]) if jbot else None
        return f_maze(out, batch.goal_dist[out.sample], max_steps, progress)


class MazeTask(_MazeFitness, Task):
    """f_maze in JBotEvolver maze files; the sample ends on collision, wrong path or destination."""

    mirror: ClassVar[bool] = False
    default_mazes: ClassVar[tuple[str, ...]]

    @property
    def off_path_is_wrong(self) -> bool:
        """Whether a cell off the sample's path ends it as a wrong path (else it is neutral ground)."""
        return True

    @property
    def wrong_exits_only(self) -> bool:
        """Of the cells off the path, only the other paths' exits are wrong: JBotEvolver's forbidden squares."""
        return self.opts.rules == "jbotevolver"

    def __init__(self, options: Options | None = None, ir_table: IRTable | None = None):
        super().__init__(options, ir_table)
        self.configs = maze_configs(self.opts.mazes, mirror=self.mirror)

    @property
    def n_configs(self) -> int:
        return len(self.configs)

    def _add(self, b, rng, cfg, n_rows):
        conf = self.configs[cfg]
        approach = getattr(self.opts, "turn_approach", None)
        side = getattr(self.opts, "side_turn_approach", None)
        if side is not None and turns_beside_straight_way(conf):
            approach = side
        add_maze_sample(
            b, conf, rng, cfg=cfg, n_ir_rows=n_rows, off_path_is_wrong=self.off_path_is_wrong,
            approach=tuple(approach) if approach is not None else None,
            wrong_exits_only=self.wrong_exits_only, squares=self.opts.rules == "jbotevolver",
            face_north=self.opts.rules == "jbotevolver" and approach is None,
        )  # fmt: skip


def _maze_opts(defaults: Sequence[str]) -> type[MazeOpts]:
    class Opts(MazeOpts):
        mazes: list[str] = Field(default_factory=lambda: list(defaults), min_length=1)

    return Opts


class SolveMazeOpts(_maze_opts(["tmaze0"])):
    # 4 = the light sensors as the paper's code ran them: a cone of +-22.5 deg, and each light looked at only
    # when JBotEvolver's ClosePhysicalObjects lists it (hevo/sim/light.py jbot_lights)
    rules_revision: ClassVar[int] = 4


class SolveMaze(MazeTask):
    """The double T-maze with its two rows of flashing lights (paper §5.2.2, Fig. 3)."""

    name = "solve-maze"
    Opts = SolveMazeOpts
    default_steps = 1000


# path 0 of each of the ten turn mazes, as the paper's code evolved and post-evaluated the turns
# (conf_examples/left_primitive.conf: `numberofmazes=10, numberofdifferentsamples=1`, so TMazeEnvironment.setup
# builds sample k in maze k mod 10 along its first S line; post-evaluation `fitnesssamples=10`).  Five of the mazes
# have a second path from the same start, which a network reading only its IR sensors cannot tell apart.
LEFT_TURN_MAZES = [f"leftturn{i}:0" for i in range(10)]


class TurnOpts(_maze_opts(LEFT_TURN_MAZES)):
    # the start this far (m, a range) before the first turn's cell centre, on the straight approach (None: the
    # maze file's start): a parent arbitrator chooses a turn only once it senses the opening
    turn_approach: Range | None = None
    # the start range for the paths whose first turn is a side opening beside a straight way on (None: as
    # `turn_approach`): there a parent sees the opening only as it passes it, so it chooses the turn later
    # than at a junction with a wall ahead
    side_turn_approach: Range | None = None
    digest_omits_default: ClassVar[tuple[str, ...]] = ("side_turn_approach",)
    rules_revision: ClassVar[int] = 4


class TurnLeft(MazeTask):
    """Ten small mazes whose paths turn left, some with hard starting poses (paper §5.2.2): path 0 of each."""

    name = "turn-left"
    Opts = TurnOpts
    default_steps = 300


class TurnRight(MazeTask):
    """The mirror images of the Turn Left mazes."""

    name = "turn-right"
    Opts = TurnOpts
    default_steps = 300
    mirror = True


class FollowWallOpts(_maze_opts([f"corridor{i}" for i in range(4)])):
    # neutral: a side alcove is neutral ground (a wall follower may go in and out); wrong: entering one ends the
    # sample as a wrong path, so the corridor must be followed past openings on either side, which is what a
    # parent arbitrator needs of "Follow Wall" at a junction it should not take
    side_openings: Literal["neutral", "wrong"] = "neutral"
    digest_omits_default: ClassVar[tuple[str, ...]] = ("side_openings",)


class FollowWall(MazeTask):
    """Four corridors of different widths; by default side alcoves are not wrong paths, only leaving the maze is."""

    name = "follow-wall"
    Opts = FollowWallOpts
    default_steps = 400

    @property
    def off_path_is_wrong(self) -> bool:
        return self.opts.side_openings == "wrong"

    @property
    def wrong_exits_only(self) -> bool:
        return False  # `side_openings: wrong` asks for every alcove to be wrong, whatever the rules


class ExitRoomOpts(Options):
    side: SizeRange = [1.0, 1.2]
    box_side: SizeRange = [0.05, 0.2]
    exit_width: float = Field(0.2, gt=0.08, le=10.0)
    three_boxes_above: float = 1.1
    # JBotEvolver's cluttered-room evaluation (ClutteredMazeEvaluationFunction) halves a colliding sample's
    # fitness; it only matters when collisions end samples, so results evolved without them keep their digest
    collided_factor: float = Field(0.5, ge=0.0, le=1.0)
    digest_omits_default: ClassVar[tuple[str, ...]] = ("collided_factor",)
    # 2: the robot starts near the room's centre, D from the start (ClutteredMazeEnvironment, hevo.tasks.room)
    rules_revision: ClassVar[int] = 2
    faithful: ClassVar[tuple[str, ...]] = ("end_on_collision", "rules", "collided_factor")


class ExitRoom(Task):
    """Find the narrow exit of a room with boxes (paper §5.2.1), f_exit_room."""

    name = "exit-room"
    Opts = ExitRoomOpts
    default_steps = 1000

    def _add(self, b, rng, cfg, n_rows):
        o = self.opts
        add_room_sample(
            b,
            rng,
            cfg=cfg,
            n_ir_rows=n_rows,
            side=tuple(o.side),
            box_side=tuple(o.box_side),
            exit_width=o.exit_width,
            three_boxes_above=o.three_boxes_above,
            start_at_centre=o.rules == "jbotevolver",
        )

    def fitness(self, out, batch, max_steps):
        f = f_exit_room(out, batch.goal_dist[out.sample], max_steps)
        return np.where(out.status == COLLIDED, f * self.opts.collided_factor, f)


class RescueOpts(Options):
    maze: str = "tmaze0"
    side: SizeRange = [1.0, 1.2]
    box_side: SizeRange = [0.05, 0.2]
    three_boxes_above: float = 1.1
    teammate_lag: int = Field(8, ge=1, le=18)  # cycles the teammate trails the robot once found
    # 3: the light sensors of the paper's code (SolveMazeOpts); 4: the robot starts near the room's centre
    # (hevo.tasks.room.centre_start).  Return to Room and the maze phase, which start elsewhere, keep their own
    rules_revision: ClassVar[int] = 4


class _RescueArena(Task):
    Opts = RescueOpts
    mode: ClassVar[str]

    def __init__(self, options: Options | None = None, ir_table: IRTable | None = None):
        super().__init__(options, ir_table)
        self.maze = load_maze(self.opts.maze)

    @property
    def n_configs(self) -> int:
        return len(self.maze.paths)

    def sim_params(self) -> SimParams:
        return replace(super().sim_params(), teammate_lag=self.opts.teammate_lag)

    def _add(self, b, rng, cfg, n_rows):
        o = self.opts
        add_rescue_sample(
            b, self.maze, cfg, rng, cfg=cfg, n_ir_rows=n_rows, mode=self.mode, side=tuple(o.side),
            box_side=tuple(o.box_side), three_boxes_above=o.three_boxes_above,
            start_heading=getattr(o, "start_heading", "in"), wrong_exits_only=o.rules == "jbotevolver",
            start_at_centre=o.rules == "jbotevolver",
        )  # fmt: skip


class Rescue(_RescueArena):
    """The complete task (paper §5): exit the room, find the teammate in the double T-maze, bring it back.

    Phases room -> maze -> return; solved when the robot is back in the room with its teammate.  Its own
    fitness is f_monolithic; a behaviour arbitrator on it normally uses the derived fitness.
    """

    name = "rescue"
    default_steps = 3000
    phases = PHASES
    milestones = ("left the room", "found the teammate")  # paper §5.1's post-evaluation of the monolithic network

    def fitness(self, out, batch, max_steps):
        return f_monolithic(out, batch.waypoint_dist[out.sample], len(self.phases))


class ReturnToRoomOpts(RescueOpts):
    # in: facing the arm's dead end, +-20 deg, as JBotEvolver starts the paper's inversetmaze0 file
    # (TMazeEnvironment `inverse`) and as the robot meets its teammate in the whole rescue; out: facing out of
    # the arm; both: either, at random; any: a uniform heading (examples/rescue's)
    start_heading: Literal["out", "in", "both", "any"] = "in"
    faithful: ClassVar[tuple[str, ...]] = (*Options.faithful, "start_heading")
    rules_revision: ClassVar[int] = 4


class ReturnToRoom(_MazeFitness, _RescueArena):
    """Paper §5.2.3: from the end of one of the four arms back to the room, the teammate in tow; f_maze with the
    room as destination (4 configurations, one per arm)."""

    name = "return-to-room"
    Opts = ReturnToRoomOpts
    default_steps = 1000


class RescueMazeOpts(RescueOpts):
    start_depth: Range = [0.0, 0.1]  # m past the door line, up the start corridor
    heading_jitter_deg: float = Field(30.0, ge=0.0, le=180.0)  # about facing up the corridor
    rules_revision: ClassVar[int] = 4  # 3: f_maze along the path; 4: the light sensors of the paper's code


class RescueMaze(_MazeFitness, _RescueArena):
    """The rescue's maze phase alone: from just inside the start corridor, the room open behind, to the
    teammate's arm; f_maze (4 configurations, one per light combination).  "Solve Maze" evolved in the maze
    file starts at the start cell's centre; in the whole rescue it is handed the robot here."""

    name = "rescue-maze"
    Opts = RescueMazeOpts
    default_steps = 1000

    def _add(self, b, rng, cfg, n_rows):
        o = self.opts
        add_rescue_sample(
            b, self.maze, cfg, rng, cfg=cfg, n_ir_rows=n_rows, mode="maze", side=tuple(o.side),
            box_side=tuple(o.box_side), three_boxes_above=o.three_boxes_above, start_depth=tuple(o.start_depth),
            heading_jitter_deg=o.heading_jitter_deg, wrong_exits_only=o.rules == "jbotevolver",
        )  # fmt: skip


Rescue.mode = "rescue"
ReturnToRoom.mode = "return"
RescueMaze.mode = "maze"


class RoomsOpts(Options):
    side: SizeRange = [0.8, 1.2]
    # 2: the dust and button sensors as JBotEvolver's LightTypeSensor reads them (angle attenuation, distance
    # from the centre, every button, noise) and 2 cycles late (hevo.sim.sensors.room_sensors, lag_room);
    # 3: the clean actuator as JBotEvolver's PreyPickerActuator (RULES), the spots and the robot's start 0.15 m
    # from the walls (hevo.tasks.rooms); 4: JBotEvolver's arena (hevo.tasks.rooms `_jbot_arena`)
    rules_revision: ClassVar[int] = 4


class CleanOpts(RoomsOpts):
    rules_revision: ClassVar[int] = 3  # Clean's single room is the same in both arenas


class _TwoRooms(Task):
    """Paper §7: the sub-tasks of the cleaning controller share the two-rooms arena (hevo.tasks.rooms)."""

    Opts = RoomsOpts
    objective: ClassVar[str]
    single_room: ClassVar[bool] = False
    default_steps = 1000
    in_pymunk = False  # doors, buttons, dust and the clean actuator are the batched simulator's only

    def _add(self, b, rng, cfg, n_rows):
        add_rooms_sample(
            b, rng, cfg=cfg, n_ir_rows=n_rows, objective=self.objective, steps=self._steps, side=tuple(self.opts.side),
            single_room=self.single_room,
            dust_margin=JBOT_DUST_MARGIN if self.opts.rules == "jbotevolver" else DUST_MARGIN,
            **({"start_margin": JBOT_START_MARGIN, "arena": "jbotevolver"} if self.opts.rules == "jbotevolver" else {}),
        )  # fmt: skip

    _steps = 3000  # dust events are drawn for this many cycles (a node's `steps` may be fewer)

    def fitness(self, out, batch, max_steps):
        return f_two_rooms(out, batch.goal_dist[out.sample], max_steps)


class MoveToButton(_TwoRooms):
    """Get within 5 cm of the start room's button: f_two_rooms with a gradient to the button."""

    name = "move-to-button"
    objective = "button"


class OpenDoor(_TwoRooms):
    """Open the doors (push the button within 20 cm of it): f_two_rooms with a gradient to the button."""

    name = "open-door"
    objective = "doors"


class ChangeRoom(_TwoRooms):
    """Push the button, cross the corridor, reach the other room: f_two_rooms towards the corridor's far end."""

    name = "change-room"
    objective = "other-room"


class _Cleaning(_TwoRooms):
    select_by = "fitness"

    def fitness(self, out, batch, max_steps):
        return out.cleaned.astype(np.float64)

    def solved(self, out):
        """Cleaning has no end state; a sample counts as solved when at least one spot was cleaned."""
        return out.cleaned > 0


class CleanRoom(_Cleaning):
    """The "Clean" primitive's task: one closed room, the robot near its centre; one point per spot cleaned,
    until time runs out or the robot collides."""

    name = "clean"
    Opts = CleanOpts
    objective = "clean"
    single_room = True


class TwoRooms(_Cleaning):
    """The whole cleaning task (3000 cycles): spots cleaned; evolution draws the dust rate p at random
    (configuration 0), and so does the post-evaluation, where the paper's 28 +- 8 spots and 2.86 crossings were
    measured ("in the ten evolutionary runs"), beside its fixed rates 1:0, 3:1, 1:1, 1:3 and 0:1 of Fig. 9
    (configurations 1-5)."""

    name = "two-rooms"
    objective = "clean"
    default_steps = 3000

    @property
    def n_configs(self) -> int:
        return 1 + len(PATTERNS)

    @property
    def train_configs(self) -> list[int]:
        return [0]

    @property
    def posteval_configs(self) -> list[int]:
        return list(range(1 + len(PATTERNS)))


TASKS: dict[str, type[Task]] = {
    t.name: t
    for t in (
        SolveMaze, TurnLeft, TurnRight, FollowWall, ExitRoom, Rescue, ReturnToRoom, RescueMaze, MoveToButton, OpenDoor,
        ChangeRoom, CleanRoom, TwoRooms,
    )
}  # fmt: skip
