"""Arbitration semantics on scripted scenarios: previous-step choice, first max on ties, reset on selection,
locking, depth > 1; and the compiled kernel running the same program as the Python controller."""

import numpy as np
import pytest

from hevo.controller.ctrnn import Layout
from hevo.controller.preprogrammed import JBOT_TURN_RAD, FollowWall, TimedTurn, Turn
from hevo.controller.program import (
    K_FSTATE,
    KIND_ARBITRATOR,
    KIND_PREPROGRAMMED,
    KIND_PRIMITIVE,
    PP_SCRIPT,
    Controller,
    Node,
    compile_program,
)
from hevo.evaluate import keyed
from hevo.sim.kernel import SimParams, simulate
from hevo.sim.world import AXLE, DT, MAX_SPEED, SENSORS
from hevo.tasks import SolveMaze

LIGHT = 4  # sensor index of light_left: the scripted input
TAU_RATE_1 = -7.5912  # tau gene giving 0.2 / tau = 1, so y(t) = w . I(t) exactly


def follower(n_children: int = 2) -> np.ndarray:
    """A 1-input, 1-hidden arbitrator whose output k is highest right after input == k / (n - 1) ... for two
    children: output 1 is the highest iff the input at the step was 1."""
    lay = Layout(1, 1, n_children)
    g = np.zeros(lay.genome_length)
    g[0] = 10.0  # w_in
    g[1] = 0.0  # w_hh
    g[2] = -5.0  # hidden bias: z = sigma(10 I - 5)
    g[3] = TAU_RATE_1
    w_out = np.linspace(-4.0, 4.0, n_children)
    g[4 : 4 + n_children] = w_out
    g[4 + n_children :] = -w_out / 2
    return g


def script(steps: int, name: str = "turn", left: float = 0.2) -> Node:
    return Node(name, KIND_PREPROGRAMMED, [], params=np.array([1, left, 1 - left, steps]), pp=PP_SCRIPT, locking=True)


def integrator(name: str = "prim") -> Node:
    """A primitive whose output creeps up while its input is 1: shows whether its state was reset."""
    lay = Layout(1, 1, 2)
    g = np.zeros(lay.genome_length)
    g[0] = 1.0
    g[3] = 0.0  # tau ~ 1.8: slow
    g[4:6] = 3.0
    g[6:8] = -1.5
    return Node(name, KIND_PRIMITIVE, [LIGHT], 1, params=g)


def constant(name: str, v: float) -> Node:
    return Node(name, KIND_PREPROGRAMMED, [], params=np.array([v, v]), pp=1)


def arbitrator(children, name="arb") -> Node:
    return Node(name, KIND_ARBITRATOR, [LIGHT], 1, children=children, params=follower(len(children)))


def drive(ctrl: Controller, inputs) -> list[str]:
    out = []
    for v in inputs:
        sv = np.zeros(7)
        sv[LIGHT] = v
        out.append(ctrl.step(sv)[1])
    return out


def test_first_child_starts_and_the_choice_uses_the_previous_step():
    ctrl = Controller(compile_program(arbitrator([constant("a", 0.5), constant("b", 0.9)])), jbot_compat=False)
    got = drive(ctrl, [0, 0, 1, 1, 0, 0])
    # step 0: all outputs 0 after the reset -> first max = child 0; then each step follows the previous input
    assert got == ["arb/a", "arb/a", "arb/a", "arb/b", "arb/b", "arb/a"]


def test_ties_pick_the_first_maximum():
    g = np.zeros(Layout(1, 1, 3).genome_length)  # every output sigma(0) = 0.5
    prog = compile_program(Node("arb", KIND_ARBITRATOR, [LIGHT], 1, [constant(c, 0.5) for c in "xyz"], params=g))
    ctrl = Controller(prog, jbot_compat=False)
    assert drive(ctrl, [1, 0, 1, 0]) == ["arb/x"] * 4


def test_a_newly_chosen_child_is_reset():
    prog = compile_program(arbitrator([constant("idle", 0.5), integrator()]))
    ctrl = Controller(prog, jbot_compat=False)
    fresh = Controller(compile_program(integrator()), jbot_compat=False)
    first = fresh.step(np.eye(7)[LIGHT])[0]
    wheels = []
    for v in [1, 1, 1, 1, 0, 0, 1, 1]:
        sv = np.zeros(7)
        sv[LIGHT] = v
        wheels.append(ctrl.step(sv))
    # the integrator runs at steps 2-4, is deactivated, and is chosen again at step 7: it starts from scratch
    assert [w[1] for w in wheels] == ["arb/idle", "arb/prim", "arb/prim", "arb/prim", "arb/prim"] + [
        "arb/idle",
        "arb/idle",
        "arb/prim",
    ]
    assert wheels[1][0] == pytest.approx(first, abs=0)
    assert wheels[7][0] == pytest.approx(first, abs=0)
    assert wheels[3][0][0] > wheels[1][0][0]  # while active it integrates


def test_a_newly_chosen_child_keeps_its_output_accumulators_by_default():
    """JBotEvolver's CTRNNMultilayer.reset() zeroes the hidden states only, and under jbot_compat its outputs
    accumulate (o(t) = sigma(o(t-1) + ...)): a re-chosen primitive goes on from the outputs it left with.  The
    tree's default (`reset_outputs: false`); test_a_newly_chosen_child_is_reset is `reset_outputs: true`."""
    arb = arbitrator([constant("idle", 0.5), integrator()])
    arb.keep_outputs = True
    prog = compile_program(arb)
    ctrl = Controller(prog, jbot_compat=True)
    row = prog.names.index("arb/prim")
    f = prog.nodes[row, K_FSTATE]
    outs, hidden = [], []
    for v in [1, 1, 1, 1, 0, 0, 1, 1]:
        sv = np.zeros(7)
        sv[LIGHT] = v
        ctrl.step(sv)
        hidden.append(ctrl.fs[f + 1])  # the primitive's y (rate, y, z, o)
        outs.append(ctrl.fs[f + 3 : f + 5].copy())
    left = outs[5]  # deactivated at step 5: the state it was left in (not stepped at 5 and 6)
    # re-chosen at step 7: its hidden state started from 0 again, its outputs from where they were
    fresh = Controller(compile_program(integrator()), jbot_compat=True)
    fresh.step(np.eye(7)[LIGHT])
    assert hidden[7] == pytest.approx(fresh.fs[1], abs=0)
    z = fresh.fs[2]
    g = integrator().params
    want = 1 / (1 + np.exp(-(left + g[6:8] + g[4:6] * z)))
    assert outs[7] == pytest.approx(want, rel=1e-12)
    assert not np.allclose(outs[7], fresh.fs[3:5])  # not the outputs of a reset from zero


def test_locking_holds_control_until_the_script_ends_and_a_new_choice_restarts_it():
    prog = compile_program(arbitrator([constant("fw", 0.9), script(4)]))
    ctrl = Controller(prog, jbot_compat=False)
    got = []
    locked = []
    for v in [1, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1]:
        sv = np.zeros(7)
        sv[LIGHT] = v
        got.append(ctrl.step(sv)[1][4:])
        locked.append(ctrl.locked)
    # chosen at step 1 (input 1 at step 0); the input drops at once, but the 4-step turn completes
    assert got == ["fw", "turn", "turn", "turn", "turn", "fw", "fw", "turn", "turn", "turn", "turn", "turn"]
    assert locked[1:5] == [True, True, True, False]
    # chosen steadily from step 7: the script ran 4 steps (7..10), released, and was started again at 11
    assert locked[7:12] == [True, True, True, False, True]


def test_depth_two_resets_the_inner_arbitrator_and_a_lock_holds_only_its_parent():
    inner = arbitrator([constant("a", 0.6), script(3, "turn")], name="inner")
    root = arbitrator([constant("fw", 0.9), inner], name="root")
    ctrl = Controller(compile_program(root), jbot_compat=False)
    got, locked = [], []
    for v in [1, 1, 1, 0, 0, 0, 0, 0, 1, 1]:
        sv = np.zeros(7)
        sv[LIGHT] = v
        got.append(ctrl.step(sv)[1])
        locked.append(ctrl.locked)
    # step 1: root picks inner (input 1 at step 0); inner was reset -> its first choice is child 0 ("a");
    # step 2: inner follows input 1 -> turn, which locks the inner arbitrator's choice (step 3: input 0 at 2
    # would not have kept it); step 4: the root, not held (JBotEvolver asks only its own child), sees the 0 of
    # step 3 and goes back to fw, abandoning the turn and its lock
    assert got[:6] == ["root/fw", "root/inner/a", "root/inner/turn", "root/inner/turn", "root/fw", "root/fw"]
    assert locked[:6] == [False, False, True, True, False, False]
    # chosen again later, the inner arbitrator starts over at its first child
    assert got[8:] == ["root/fw", "root/inner/a"]


def test_active_shares_count_the_cycles_under_each_child_of_the_root():
    inner = arbitrator([constant("a", 0.6), script(3, "turn")], name="inner")
    prog = compile_program(arbitrator([constant("fw", 0.9), inner], name="root"))
    row = {n: i for i, n in enumerate(prog.names)}
    leaves = np.array([row["root/fw"]] * 2 + [row["root/inner/a"], row["root/inner/turn"]] * 3 + [-1] * 4)
    assert prog.active_shares(leaves) == {"fw": 0.25, "inner": 0.75}
    assert compile_program(constant("fw", 0.9)).active_shares(leaves) == {}


def test_compile_rejects_two_evolving_nodes_and_one_child_arbitrators():
    a = Node("a", KIND_PRIMITIVE, [0], 2)
    b = Node("b", KIND_PRIMITIVE, [0], 2)
    with pytest.raises(ValueError, match="one node"):
        compile_program(Node("r", KIND_ARBITRATOR, [0], 2, [a, b], params=np.zeros(Layout(1, 2, 2).genome_length)))
    with pytest.raises(ValueError, match="two children"):
        compile_program(Node("r", KIND_ARBITRATOR, [0], 2, [a]))


def test_jbotevolvers_turn_stops_once_the_heading_turned_pi_over_2_minus_0_05():
    """TurnLeftBehavior checks the heading turned before each cycle's move and, at the first cycle that finds
    it at pi/2 - 0.05 or more, stops the wheels and releases the lock; its wheels move the robot directly."""
    for behaviour, sign in (("turn-left", 1.0), ("turn-right", -1.0)):
        ctrl = Controller(compile_program(Turn(behaviour=behaviour).node("t")))
        heading, cycles = 0.0, 0
        while True:
            cycles += 1
            wheels, _ = ctrl.step(np.zeros(len(SENSORS)))
            vl, vr = ((wheels[:2] - 0.5) * 2 * MAX_SPEED).tolist()
            if abs(heading) >= JBOT_TURN_RAD:  # the closed loop's end
                assert (vl, vr) == (0.0, 0.0) and not ctrl.locked
                break
            assert ctrl.locked and vl == pytest.approx(-sign * 0.01) and vr == pytest.approx(sign * 0.01)
            heading += DT * (vr - vl) / AXLE
        assert cycles == 42 and sign * heading == pytest.approx(41 * DT * 0.02 / AXLE)
        wheels, _ = ctrl.step(np.zeros(len(SENSORS)))  # chosen again: a new turn
        assert ctrl.locked and wheels[1] - wheels[0] == pytest.approx(sign * 0.1)
    # in the simulator, noise off: the whole turn in the cycles it runs (a behaviour sets the wheels itself, so
    # the pose after cycle 0 has turned already; a network's command would move the robot a cycle later)
    prog = compile_program(Turn(behaviour="turn-left").node("tl"))
    batch = SolveMaze().samples([keyed(3, 0, 0)], [0])
    quiet = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False)
    _, rec = simulate(np.zeros((1, 0)), batch, program=prog, steps=44, params=quiet, record=1)
    turned = np.diff(np.concatenate([batch.start[:1, 2], rec.poses[0, :, 2]]))
    assert (turned[:41] > 0).all() and turned[41] == 0.0 and turned[42] > 0  # 41 cycles, the stop, a new turn
    assert rec.poses[0, 40, 2] - batch.start[0, 2] == pytest.approx(41 * DT * 0.02 / AXLE)
    assert 40 * DT * 0.02 / AXLE < JBOT_TURN_RAD <= 41 * DT * 0.02 / AXLE


def test_jbotevolvers_follow_wall_keeps_its_distance_to_the_nearer_wall():
    """MoveForwardBehavior by hand: 0.1 m/s, one wheel 7.5 % slower; a wall read above 0.8 is steered away
    from, else the robot turns away from the nearer wall while it nears it and towards it while it recedes.
    The last reading is kept through a re-selection, as JBotEvolver's behaviour keeps it."""
    full, slow = 1.0, 0.5 + 0.1 * 0.925 / (2 * MAX_SPEED)
    r, lft = SENSORS.index("ir_right"), SENSORS.index("ir_left")
    cases = [  # (left, right) -> (left wheel, right wheel)
        ((0.0, 0.0), (full, full)),  # nothing in sight: straight, nothing kept
        ((0.5, 0.1), (slow, full)),  # first reading kept (0.5), not nearer than it: towards the left wall
        ((0.6, 0.1), (full, slow)),  # nearing it: away
        ((0.55, 0.1), (slow, full)),  # receding: towards
        ((0.9, 0.1), (full, slow)),  # nearer than 0.8: away, 0.55 still kept
        ((0.56, 0.1), (full, slow)),  # nearer than 0.55: away
        ((0.1, 0.3), (full, slow)),  # the right wall nearer, 0.3 < 0.56 kept: receding, towards it
        ((0.1, 0.4), (slow, full)),  # nearing it: away
        ((0.2, 0.2), (full, full)),  # level: straight
    ]
    ctrl = Controller(compile_program(FollowWall().node("fw")))
    for (left, right), want in cases:
        sv = np.zeros(len(SENSORS))
        sv[lft], sv[r] = left, right
        assert ctrl.step(sv)[0][:2].tolist() == pytest.approx(list(want)), (left, right)
    assert ctrl.fs[ctrl.prog.nodes[0, K_FSTATE]] == pytest.approx(0.4)
    kids = [FollowWall().node("fw"), Turn(behaviour="turn-left").node("tl")]
    # kept (JBotEvolver's reset, `reset_outputs: false`): 0.5 is nearer than the 0.4 kept, away from the right
    # wall; zeroed: 0.5 is the first reading, not nearer than itself, towards it
    for keep, want in ((True, (slow, full)), (False, (full, slow))):
        arb = Node("arb", KIND_ARBITRATOR, [LIGHT], 1, kids, params=follower(), keep_outputs=keep)
        ctrl = Controller(compile_program(arb))
        sv = np.zeros(len(SENSORS))
        sv[r] = 0.4
        ctrl.step(sv)  # follow wall, keeps 0.4
        sv[LIGHT] = 1.0
        ctrl.step(sv)
        sv[LIGHT] = 0.0
        ctrl.step(sv)  # the turn, locked ...
        while ctrl.locked:
            ctrl.step(sv)
        sv[r] = 0.5
        wheels, active = ctrl.step(sv)  # ... then follow wall again, reset
        assert active == "arb/fw" and wheels[:2].tolist() == pytest.approx(list(want))


def test_hevo_0_1_turn_rotates_ninety_degrees_without_noise():
    prog = compile_program(TimedTurn(behaviour="turn-left", style="hevo-0.1", forward_steps=0).node("tl"))
    task = SolveMaze()
    batch = task.samples([keyed(3, 0, 0)], [0])
    quiet = SimParams(wheel_noise=0.0, ir_noise=False, end_on_collision=False)
    _, rec = simulate(np.zeros((1, 0)), batch, program=prog, steps=9, params=quiet, record=1)
    turned = rec.poses[0, -1, 2] - batch.start[0, 2]  # 8 cycles of turning start one cycle late (latency)
    assert np.degrees(turned) == pytest.approx(90.0, abs=1e-6)
    prog = compile_program(TimedTurn(behaviour="turn-right", style="hevo-0.1", forward_steps=0).node("tr"))
    _, rec = simulate(np.zeros((1, 0)), batch, program=prog, steps=9, params=quiet, record=1)
    assert np.degrees(rec.poses[0, -1, 2] - batch.start[0, 2]) == pytest.approx(-90.0, abs=1e-6)


def test_kernel_and_python_controller_run_the_same_program():
    """Feed the sensors the kernel recorded to the Python controller: same active primitive every cycle."""
    rng = np.random.default_rng(5)
    lay = Layout(6, 4, 3)
    genomes = rng.normal(0, 2, (4, lay.genome_length))
    kids = [FollowWall().node("fw"), Turn(behaviour="turn-left").node("tl"), Turn(behaviour="turn-right").node("tr")]
    prog = compile_program(Node("arb", KIND_ARBITRATOR, [0, 1, 2, 3, 4, 5], 4, kids))
    task = SolveMaze()
    batch = task.samples([keyed(9, 0, k) for k in range(4)], [0, 1, 2, 3])
    out, rec = simulate(genomes, batch, program=prog, steps=400, params=task.sim_params(), record=16)
    for e in range(16):
        ctrl = Controller(prog, genomes[out.genome[e]])
        leaves = [prog.names.index(ctrl.step(rec.sensors[e, t])[1]) for t in range(out.steps[e])]
        assert leaves == rec.leaves[e, : out.steps[e]].tolist()
    assert len(set(rec.leaves[rec.leaves >= 0].tolist())) == 3, "the scenario exercises every child"
    assert prog.nodes[1, K_FSTATE] == 3 * 4 + 3 and prog.n_fstate == 16  # Follow Wall keeps one reading
