"""Generated C against the Python fixed-point reference, bit for bit, on the host, an AVR (16-bit int, simavr)
and a Cortex-M4 (QEMU); saturation under extreme weights; the 16-bit-int hazard a missing widening would be;
the float and fixed-point trees side by side."""

import dataclasses
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import require

from hevo.codegen.emit import NameError_, c_name, generate
from hevo.codegen.harness import TARGETS, build_and_run, recorded_trace, reference_run
from hevo.controller.ctrnn import Layout
from hevo.controller.fixed import ONE, Y_SAT, QuantisationError, quantise
from hevo.controller.fixed_nb import new_state, reference_step
from hevo.controller.preprogrammed import FollowWall, PushButton, Turn
from hevo.controller.program import KIND_ARBITRATOR, KIND_PRIMITIVE, Controller, Node, compile_program
from hevo.pipeline import Resolver
from hevo.tasks import TASKS
from hevo.tree import load_tree

ROOT = Path(__file__).resolve().parents[1]
STEPS = 10_000


def need(target):
    require(target)


def example_programs():
    """Every shipped example tree whose selected results are there, as (name, program)."""
    out = []
    for name in ("tmaze-hybrid", "rescue", "monolithic", "cleaning"):
        tree = load_tree(ROOT / "examples" / name / "tree.yaml")
        res = Resolver(tree)
        if all(res.status(n).state == "done" for n in tree.order()):
            out.append((name, res.program()))
    return out


def synthetic(rng, extreme=False):
    """A depth-2 tree with every kind of node: evolved primitives (one with the clean output), a locking
    script, a linear reflex, an offline behaviour and two arbitrators, the root keeping a newly chosen child's
    output accumulators (JBotEvolver's reset), the inner one zeroing them."""

    def genes(a, b, c):
        n = Layout(a, b, c).genome_length
        return rng.choice([-10.0, 10.0], n) if extreme else rng.normal(0, 3, n).clip(-10, 10)

    ir = [0, 1, 2, 3]
    inner = Node("inner", KIND_ARBITRATOR, ir + [4], 4, params=genes(5, 4, 3), children=[
        Node("prim", KIND_PRIMITIVE, ir, 5, params=genes(4, 5, 2)),
        Turn(behaviour="turn-left").node("tl"),
        PushButton().node("push"),
    ])  # fmt: skip
    root = Node("root", KIND_ARBITRATOR, list(range(17)), 6, params=genes(17, 6, 3), keep_outputs=True, children=[
        inner, FollowWall().node("fw"), Node("cleaner", KIND_PRIMITIVE, list(range(12)), 3, n_out=3,
                                             params=genes(12, 3, 3)),
    ])  # fmt: skip
    return compile_program(root)


CASES = [("synthetic", lambda: synthetic(np.random.default_rng(1))),
         ("extreme", lambda: synthetic(np.random.default_rng(2), extreme=True))] + [
    (name, (lambda p=prog: p)) for name, prog in example_programs()
]  # fmt: skip


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """Each case quantised, generated, and its Python reference hash over STEPS cycles."""
    out = {}
    for name, make in CASES:
        fp = quantise(make())
        d = tmp_path_factory.mktemp(f"gen-{name}")
        generate(fp, name, d)
        out[name] = (fp, d, f"hevo_{c_name(name)}".lower(), reference_run(fp, 2024, STEPS))
    return out


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("case", [c for c, _ in CASES])
def test_generated_c_is_bit_exact_with_the_python_reference(generated, tmp_path, case, target):
    need(target)
    fp, d, prefix, ref = generated[case]
    got = build_and_run(target, d, prefix, tmp_path, 2024, STEPS)
    assert got.checkpoints == ref.checkpoints  # every 1000 cycles: the first divergence is located
    assert got.hash == ref.hash
    if target == "avr":
        assert 0 < got.cycles_max < 147_000, "a control step within 10 ms of the e-puck1's 14.7 MIPS"


def test_extreme_weights_saturate_the_state():
    fp = quantise(synthetic(np.random.default_rng(2), extreme=True))
    st = new_state(fp)
    seen = set()
    for t in range(300):
        reference_step(fp, st, [ONE if (t // 7 + i) % 2 else 0 for i in range(17)])
        seen.update(abs(v) for v in st.y)
    assert Y_SAT in seen  # the hidden state hit its bound (0.2 / tau = 2 cannot be proved bounded)


def test_a_product_not_widened_is_caught_on_the_16_bit_target(generated, tmp_path):
    need("avr")
    fp, d, prefix, ref = generated["synthetic"]
    broken = tmp_path / "broken"
    shutil.copytree(d, broken)
    rt = (d / "hevo_runtime.h").read_text()
    bad = rt.replace("acc += (int32_t)RDP16(w) * x[0];", "acc += RDP16(w) * x[0];")
    bad = bad.replace("acc += (int32_t)RDP16(w + 1) * x[1];", "acc += RDP16(w + 1) * x[1];")
    assert bad.count("acc += RDP16(") == 3
    (broken / "hevo_runtime.h").write_text(bad)
    assert build_and_run("host", broken, prefix, tmp_path / "h", 2024, 2000).hash == reference_run(fp, 2024, 2000).hash
    assert build_and_run("avr", broken, prefix, tmp_path / "a", 2024, 2000).hash != reference_run(fp, 2024, 2000).hash


def test_fixed_point_follows_the_float_tree():
    prog = synthetic(np.random.default_rng(3))
    fp = quantise(prog)
    ctrl, st = Controller(prog), new_state(fp)
    rng = np.random.default_rng(4)
    errs, same = [], 0
    x = np.zeros(17)
    for t in range(400):
        if t % 40 == 0:
            x = rng.uniform(0, 1, 17)
        w, leaf = ctrl.step(x)
        lft, rgt, _, row = reference_step(fp, st, [int(round(v * ONE)) for v in x])
        errs.append(max(abs(w[0] - lft / ONE), abs(w[1] - rgt / ONE)))
        same += fp.names[row] == leaf
    assert same >= 0.95 * 400
    assert np.median(errs) < 0.01


def test_an_arbitrator_whose_outputs_both_saturate_picks_the_higher_in_fixed_point_too():
    """Q12 outputs of pre-activations 9 and 12 both read 4095; the fixed point must still pick the second, as
    the float tree does, not the first of a tie."""
    genome = np.zeros(Layout(1, 1, 2).genome_length)
    genome[-2:] = [9.0, 12.0]  # output biases; the hidden-to-output weights are 0
    children = [FollowWall().node("fw"), Turn(behaviour="turn-left").node("tl")]
    prog = compile_program(Node("arb", KIND_ARBITRATOR, [0], 1, params=genome, children=children))
    fp = quantise(prog)
    ctrl, st = Controller(prog), new_state(fp)
    for _ in range(5):
        _, leaf = ctrl.step(np.zeros(17))
        *_, row = reference_step(fp, st, [0] * 17)
        assert fp.names[row] == leaf
    assert leaf.endswith("tl") and int(st.o[0]) == int(st.o[1]) == ONE - 1


def test_quantisation_refuses_sums_that_could_overflow_and_names_that_are_keywords():
    rng = np.random.default_rng(5)
    big = Node("big", KIND_PRIMITIVE, list(range(17)), 20, params=np.full(Layout(17, 20, 2).genome_length, 10.0))
    with pytest.raises(QuantisationError, match="more than int32"):
        quantise(compile_program(big))
    with pytest.raises(QuantisationError, match="under evolution"):
        quantise(compile_program(Node("e", KIND_PRIMITIVE, [0], 2)))
    with pytest.raises(NameError_, match="C keyword"):
        c_name("while")
    assert c_name("turn-left") == "turn_left" and re.match(r"^n_", c_name("2rooms"))
    del rng


def test_ir_input_inverts_the_table_as_the_simulator_does():
    from hevo.controller.robot_io import ir_input, ir_inverse
    from hevo.sim.tables import default_ir_table, raw_to_input

    t, inv = default_ir_table(), ir_inverse()
    err = max(abs(ir_input(inv, r) / ONE - raw_to_input(t.distances_cm, t.avg_coef, float(r))) for r in range(4200))
    assert err < 1e-3
    assert ir_input(inv, 0) == 0 and ir_input(inv, 9) == 0 and ir_input(inv, 4095) == ONE


def test_flash_detector_latches_fifteen_cycles_on_a_drop_below_the_baseline():
    from hevo.controller.robot_io import FlashDetector

    f = FlashDetector()
    seq = [3950] * 20 + [3800] * 40 + [3950] * 20  # a flash: ambient readings drop (higher = darker)
    out = [f.step(a) for a in seq]
    assert out[:20] == [0] * 20 and out[20:35] == [ONE] * 15 and out[35] == 0
    assert sum(v > 0 for v in out) == 15  # the baseline caught up while the light stayed on: no second flash


def test_the_compiled_fixed_point_controller_is_the_reference():
    from hevo.controller.fixed_nb import arrays, fixed_reset, fixed_step

    for seed, extreme in ((1, False), (2, True)):
        fp = quantise(synthetic(np.random.default_rng(seed), extreme=extreme))
        nodes, links, prm, rates, lut = arrays(fp)
        y, z = np.zeros(fp.n_hidden, np.int64), np.zeros(fp.n_hidden, np.int64)
        o, u, ist = np.zeros(fp.n_out, np.int64), np.zeros(fp.n_out, np.int64), np.zeros(fp.n_istate, np.int64)
        ny, out = np.zeros(64, np.int64), np.zeros(3, np.int64)
        fixed_reset(nodes, prm, lut, y, z, o, u, ist)
        st = new_state(fp)
        rng = np.random.default_rng(0)
        for _ in range(2000):
            x = rng.integers(0, ONE + 1, 17)
            want = reference_step(fp, st, [int(v) for v in x])
            leaf = fixed_step(nodes, links, prm, rates, lut, x.astype(np.int64), y, z, o, u, ist, ny, out, True)
            assert (int(out[0]), int(out[1]), int(out[2]), int(leaf)) == want


@pytest.mark.parametrize("case", [name for name, _ in example_programs()])
def test_fixed_point_tree_solves_as_the_float_tree_in_the_simulator(case):
    """No systematic difference over >= 500 post-evaluation samples of the root's task.

    Quantisation moves a trajectory slightly, and over a long chaotic episode (the rescue: 3000 cycles) that
    alone flips many samples either way; what must not happen is a bias.  Paired sign test: the samples only
    the float tree solves and those only the fixed-point tree solves differ by at most 3 sigma."""
    from hevo.evaluate import Subject, posteval_samples
    from hevo.sim.kernel import simulate

    tree = load_tree(ROOT / "examples" / case / "tree.yaml")
    prog = Resolver(tree).program()
    spec = tree.nodes[tree.root]
    subject = Subject(spec, spec.make_task(), prog)
    per_config = -(-500 // len(subject.task.posteval_configs))
    batch = posteval_samples(subject, per_config)
    solved = []
    for fixed in (None, quantise(prog)):
        out, _ = simulate(np.zeros((1, 0)), batch, program=prog, steps=spec.max_steps, params=subject.task.sim_params(),
                          fixed=fixed)  # fmt: skip
        solved.append(subject.task.solved(out))
    float_only = int((solved[0] & ~solved[1]).sum())
    fixed_only = int((solved[1] & ~solved[0]).sum())
    assert abs(float_only - fixed_only) <= 3 * np.sqrt(float_only + fixed_only) + 1, (float_only, fixed_only)
    assert float_only + fixed_only < batch.size / 2  # most samples end the same way


def _root_task(name: str):
    tree = load_tree(ROOT / "examples" / name / "tree.yaml")
    return tree.nodes[tree.root].make_task()


TRACE_CASES = [("synthetic", lambda: synthetic(np.random.default_rng(1)), "solve-maze")] + [
    (name, (lambda p=prog: p), name) for name, prog in example_programs()
]  # fmt: skip


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("case", [c for c, _, _ in TRACE_CASES])
def test_traces_recorded_from_simulated_episodes_are_bit_exact(tmp_path, case, target):
    need(target)
    make, where = next((m, t) for c, m, t in TRACE_CASES if c == case)[0:2]
    prog = make()
    task = TASKS[where]() if case == "synthetic" else _root_task(where)  # the root's own task options
    trace = recorded_trace(prog, task)
    assert len(trace) == 960 and trace.max() > 0
    fp = quantise(prog)
    prefix = f"hevo_{c_name(case)}".lower()
    generate(fp, case, tmp_path / "gen")
    ref = reference_run(fp, 5, STEPS, trace=trace)  # the trace ten times over, the state carried on
    got = build_and_run(target, tmp_path / "gen", prefix, tmp_path / "work", 5, STEPS, trace=trace)
    assert got.hash == ref.hash and got.checkpoints == ref.checkpoints


@pytest.mark.parametrize("table", ["nodes", "links", "params", "rates", "lut"])
def test_one_more_on_any_table_entry_is_caught_by_the_harness(tmp_path, table):
    """Mutation test of the equivalence check: C generated from a table with one entry off by one (anywhere:
    an unused column, a flat end of the sigmoid table) hashes differently from the reference of the true table,
    or, where the entry sends an index out of its array, the generator refuses the table."""
    need("host")
    fp = quantise(synthetic(np.random.default_rng(1)))
    ref = reference_run(fp, 1, 1000)
    arr = getattr(fp, table)
    rng = np.random.default_rng(len(table))
    built = 0
    for k, flat in enumerate(rng.integers(0, arr.size, 4)):
        mutated = dataclasses.replace(fp, **{table: arr.copy()})
        getattr(mutated, table).flat[flat] += 1
        d = tmp_path / f"m{k}"
        try:
            generate(mutated, "mutant", d)
        except QuantisationError as e:
            assert table == "nodes" and "out of range" in str(e)
            continue
        run = build_and_run("host", d, "hevo_mutant", d / "w", 1, 1000)
        assert run.hash != ref.hash, f"{table} entry {flat} + 1 went unnoticed"
        built += 1
    assert built >= 2
    generate(fp, "same", tmp_path / "same")  # and the true table matches
    assert build_and_run("host", tmp_path / "same", "hevo_same", tmp_path / "sw", 1, 1000).hash == ref.hash


def test_a_node_table_sending_an_index_out_of_its_array_is_refused_before_any_step():
    """The compiled walkers do not check bounds: every +1 on the node table is either refused by check_tables
    or steps within its arrays (a miss here shows as a corrupted heap, not a failed assertion)."""
    fp = quantise(synthetic(np.random.default_rng(1)))
    refused = 0
    for flat in range(fp.nodes.size):
        bad = dataclasses.replace(fp, nodes=fp.nodes.copy())
        bad.nodes.flat[flat] += 1
        try:
            st = new_state(bad)
        except QuantisationError as e:
            assert "out of range" in str(e)
            refused += 1
            continue
        for _ in range(50):
            reference_step(bad, st, [ONE // 2] * 17)
    assert 0 < refused < fp.nodes.size


RATE_TIMES_CHECK = r"""
#include <stdio.h>
void %(prefix)s_offline(uint8_t node) { (void)node; }
static uint32_t s = 2463534242u;
static uint32_t next(void) { s ^= s << 13; s ^= s >> 17; s ^= s << 5; return s; }
static int check(uint16_t rate, int32_t delta)
{
    int64_t want = ((int64_t)rate * delta + ((int64_t)1 << (Q_RATE - 1))) >> Q_RATE;
    return (int32_t)want != rate_times(rate, delta);
}
int main(void)
{
    long bad = 0, i;
    const int32_t edge[] = { 0, 1, -1, 2, -2, 65535, -65536, 65536, -65537, (1L << 29) - 1, -(1L << 29) + 1 };
    const uint16_t rates[] = { 0, 1, 16384, 32767, 32768, 65535 };
    unsigned e, r;
    for (e = 0; e < sizeof edge / sizeof edge[0]; e++)
        for (r = 0; r < sizeof rates / sizeof rates[0]; r++)
            bad += check(rates[r], edge[e]);
    for (i = 0; i < 4000000L; i++) {
        int32_t delta = (int32_t)next() >> (2 + next() %% 30); /* every magnitude below 2^29 */
        bad += check((uint16_t)next(), delta);
    }
    printf("%%ld\n", bad);
    sigma(0); hevo_init(); /* the rest of the runtime is used */
    return 0;
}
"""


def test_the_runtime_forms_rate_times_delta_as_the_64_bit_product_does(generated, tmp_path):
    """rate x (S - y) >> Q_RATE from two 16 x 16-bit products equals the exact product for every |S - y| below
    2^29, the bound the accumulator analysis and the saturated hidden state keep (firmware/hevo_runtime.h)."""
    import subprocess

    need("host")
    _, d, prefix, _ = generated["synthetic"]
    src = tmp_path / "rate_times.c"
    src.write_text(f'#include "{prefix}.c"\n' + RATE_TIMES_CHECK % {"prefix": prefix})
    exe = tmp_path / "rate_times"
    subprocess.run(["gcc", "-std=c99", "-O2", "-I", str(d), str(src), "-o", str(exe)], check=True)
    assert subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.strip() == "0"
