"""hevo's simulator held to JBotEvolver d9539d0, the code the paper ran (tools/jbot_compare.py recorded its side).

The evolved Turn Left, Turn Right and Follow Wall of examples/rescue-fig4 (their genomes as recorded: the turns
the ones evolved on all fifteen turn paths, before they took JBotEvolver's ten), each in
every maze of its task, four forward-driving random networks with light inputs in the double T-maze's four
light configurations, and Fig. 6's hybrid controller (an arbitrator over JBotEvolver's corridor and turn
behaviours, tools/jbot_compare.py `hybrid_genomes`) in the same four; noise and randomisation off on both sides,
hevo's sensors reading the table rows JBotEvolver's drew.  Where a ray meets an internal end face of
JBotEvolver's overlapping wall rectangles, which hevo merges (docs/simulator.md, "Deviations from JBotEvolver"),
the poses drift by millimetres; where one of JBotEvolver's turns crosses a heading of +-pi, which ends it at
once (it compares headings wrapped to [-pi, pi]; hevo's turns run their whole angle), the episodes part from
there; elsewhere they agree to the 10^-6 m JBotEvolver printed.

The two-rooms sensors (tests/data/jbotevolver-rooms-d9539d0.npz): PreySensor's and WallButtonSensor's readings
at 660 poses among five dust spots and TwoRoomsEnvironment's buttons, noise off, against hevo's `room_sensors`
under Fig. 8's parameters.  They agree to the 10^-9 JBotEvolver printed, except where JBotEvolver's single
wrap of a button's angle leaves it beyond pi and the right button sensor reads nothing (docs/simulator.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from hevo.evaluate import keyed
from hevo.tasks import TASKS
from hevo.tasks.rooms import jbot_arena
from tools.jbot_compare import (
    ARENA_DATA,
    ARENAS,
    DATA,
    ROOM_BUTTONS,
    ROOMS_DATA,
    arena_difference,
    hevo_episode,
    hevo_room_sensors,
    jbot_button_wraps,
)

RECORDED = np.load(DATA)
EPISODES = sorted({k.rsplit("/", 1)[0] for k in RECORDED.files})


def _run(key: str) -> tuple[dict, dict]:
    task, _, sample = key.split("/")
    jb = {f: RECORDED[f"{key}/{f}"] for f in ("poses", "ir", "light", "fitness")}
    rec = {f: RECORDED[f"{key}/{f}"] for f in ("genome", "rows", "hidden", "steps", "light_rows")}
    h = hevo_episode(
        task, int(sample), rec["genome"], rec["rows"], int(rec["hidden"]), int(rec["steps"]), rec["light_rows"]
    )
    return h, jb


def _wrapped_turn(key: str, h: dict, jb: dict) -> int | None:
    """The first step at which JBotEvolver's heading wrapped past +-pi while a turn behaviour ran (rows 2, 3 of
    examples/tmaze-fig6's program: turn-left, turn-right), for the hybrid controller's episodes."""
    if not key.startswith("hybrid"):
        return None
    m = min(h["steps"], len(jb["poses"]))
    jumps = np.abs(np.diff(jb["poses"][:m, 2])) > np.pi
    hits = np.flatnonzero(jumps & (h["leaves"][1:m] >= 2))
    return int(hits[0]) + 1 if hits.size else None


def test_the_recording_covers_the_primitives_the_lights_and_the_behaviours():
    tasks = {k.split("/")[0] for k in EPISODES}
    assert tasks == {"turn-left", "turn-right", "follow-wall", "solve-maze", "hybrid"} and len(EPISODES) == 52
    lit = [k for k in EPISODES if k.startswith("solve-maze") and (RECORDED[f"{k}/light"] > 0).any()]
    assert len(lit) >= 8, "the light sensors fire in the recorded T-maze episodes"


@pytest.mark.parametrize("key", EPISODES)
def test_each_episode_ends_as_in_jbotevolver(key):
    h, jb = _run(key)
    wrap = _wrapped_turn(key, h, jb)
    if wrap is not None:  # the same, step for step, up to the turn JBotEvolver ends at +-pi
        assert np.abs(h["poses"][:wrap, :2] - jb["poses"][:wrap, :2]).max() < 2e-6
        return
    assert h["steps"] == len(jb["poses"]), "the episode ends at the same control step"
    # f_maze along the path, as TMazeEvaluationFunction scored it
    assert h["fitness"] == pytest.approx(float(jb["fitness"]), abs=2e-3)
    assert np.abs(h["poses"][:, :2] - jb["poses"][:, :2]).max() < 5e-3
    # the light sensors: the cone, the rows, the looks JBotEvolver's ClosePhysicalObjects allows, the latch
    assert np.abs(h["light"] - jb["light"]).max() < 1e-6


def test_most_episodes_agree_step_for_step_to_the_micrometre():
    exact = []
    for key in EPISODES:
        h, jb = _run(key)
        if _wrapped_turn(key, h, jb) is not None:
            continue
        pos = np.abs(h["poses"][:, :2] - jb["poses"][:, :2]).max()
        ir = np.abs(h["ir"] - jb["ir"]).max()
        exact.append(pos < 2e-6 and ir < 2e-6)
        if exact[-1]:
            assert h["fitness"] == pytest.approx(float(jb["fitness"]), abs=1e-4)
    assert sum(exact) >= 20, f"{sum(exact)} of {len(exact)} episodes identical"


ROOMS = np.load(ROOMS_DATA)


def test_the_dust_sensors_read_what_jbotevolvers_prey_sensor_reads_at_every_pose():
    h = hevo_room_sensors(ROOMS["spots"], ROOMS["poses"])
    jb = ROOMS["now"]
    assert (jb[:, :8] > 0).sum() >= 500, "the poses put spots in the cones"
    assert np.abs(h["now"][:, :8] - jb[:, :8]).max() < 2e-9


def test_the_button_sensors_agree_except_where_jbotevolvers_angle_wraps_wrongly():
    h = hevo_room_sensors(ROOMS["spots"], ROOMS["poses"])["now"][:, 8:]
    jb = ROOMS["now"][:, 8:]
    wraps = jbot_button_wraps(ROOMS["poses"], ROOM_BUTTONS).any(axis=2)
    assert (jb > 0).sum() >= 500
    assert np.abs(h - jb)[~wraps].max() < 2e-9
    differ = np.abs(h - jb) > 2e-9
    assert differ.sum() >= 20, "the poses reach JBotEvolver's blind angle"
    # only the right sensor (330 degrees), only reading less than hevo (nothing, with one button in reach)
    assert not differ[:, 0].any() and (jb[differ] < h[differ]).all()


def test_the_network_reads_the_dust_and_button_sensors_two_cycles_late_as_in_jbotevolver():
    h = hevo_room_sensors(ROOMS["spots"], ROOMS["poses"])["read"]
    jb = ROOMS["read"]
    assert not jb[:2].any() and not h[:2].any()
    clean = ~jbot_button_wraps(ROOMS["poses"], ROOM_BUTTONS).any(axis=(1, 2))[:-2]
    assert np.abs(h[2:] - jb[2:])[clean].max() < 2e-9
    assert np.abs(jb[2:] - ROOMS["now"][:-2]).max() == 0.0


ARENA = np.load(ARENA_DATA)


@pytest.mark.parametrize(("side", "lc"), ARENAS)
def test_the_two_rooms_walls_doors_and_buttons_are_jbotevolvers(side, lc):
    jb = tuple(ARENA[f"{side}/{lc}/{k}"] for k in ("rects", "door", "buttons"))
    d = arena_difference(jb, jbot_arena(side, lc))
    assert d["points"] > 300_000 and d["walls"] == 0 and d["doors"] == 0 and d["buttons"] == 0.0
    # and the comparison sees a corridor 1 cm longer
    d = arena_difference(jb, jbot_arena(side, lc + 0.01))
    assert d["walls"] > 1000 and d["doors"] > 500 and d["buttons"] > 0.004


def test_the_two_rooms_tasks_draw_jbotevolvers_arena_and_clean_keeps_its_room():
    batch = TASKS["move-to-button"]().samples([keyed(3, k, 0) for k in range(40)], [0] * 40)
    lc = 2 * np.abs(batch.buttons[:, 1, 0])
    assert lc.min() >= 0.4 and lc.max() <= 0.6 and lc.max() - lc.min() > 0.1
    side = batch.areas[:, 1, 2] - batch.areas[:, 1, 0] + 0.1
    assert np.allclose(side, batch.areas[:, 1, 3] - batch.areas[:, 1, 1] + 0.1)  # square
    assert side.min() >= 0.8 and side.max() <= 1.2
    assert np.allclose(batch.buttons[:, :, 1], [-0.25, 0.25])
    assert TASKS["clean"]().opts.digest_dump()["rules_revision"] == 3
    assert TASKS["open-door"]().opts.digest_dump()["rules_revision"] == 4
