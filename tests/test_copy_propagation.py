"""The episode kernel's copy propagation (hevo/sim/jitopts.py): the copies it finds are numba's own, restricted to
reference-counted values, and propagating them leaves no counting copy of an inlined function's array argument
and changes no result."""

from __future__ import annotations

import numba as nb
import numpy as np
from numba.core import ir, ir_utils
from numba.core.compiler import CompilerBase, DefaultPassBuilder
from numba.core.compiler_machinery import FunctionPass, register_pass
from numba.core.typed_passes import NopythonRewrites

from hevo.sim.jitopts import CopyPropagating, PropagateCopies, _counted, counted_copies

SEEN: dict[str, object] = {}


@register_pass(mutates_CFG=False, analysis_only=True)
class _Compare(FunctionPass):
    _name = "hevo_test_compare_copies"

    def __init__(self) -> None:
        FunctionPass.__init__(self)

    def run_pass(self, state) -> bool:
        blocks, typemap = state.func_ir.blocks, state.typemap
        theirs, _ = ir_utils.copy_propagate(blocks, typemap)
        SEEN["numba"] = {b: {c for c in cs if _counted(typemap[c[0]])} for b, cs in theirs.items()}
        SEEN["hevo"] = counted_copies(blocks, typemap)
        SEEN["array copies"] = _array_copies(state)
        return False


def _array_copies(state) -> int:
    return sum(
        isinstance(st, ir.Assign) and isinstance(st.value, ir.Var) and _counted(state.typemap[st.target.name])
        for block in state.func_ir.blocks.values()
        for st in block.body
    )


@register_pass(mutates_CFG=False, analysis_only=True)
class _CountAfter(FunctionPass):
    _name = "hevo_test_count_copies_after"

    def __init__(self) -> None:
        FunctionPass.__init__(self)

    def run_pass(self, state) -> bool:
        SEEN["array copies after"] = _array_copies(state)
        return False


class _Propagating(CompilerBase):
    def define_pipelines(self):
        pm = DefaultPassBuilder.define_nopython_pipeline(self.state)
        pm.add_pass_after(PropagateCopies, NopythonRewrites)
        pm.add_pass_after(_CountAfter, PropagateCopies)
        pm.finalize()
        return [pm]


class _Comparing(CompilerBase):
    def define_pipelines(self):
        pm = DefaultPassBuilder.define_nopython_pipeline(self.state)
        pm.add_pass_after(_Compare, NopythonRewrites)
        pm.finalize()
        return [pm]


@nb.njit(inline="always")
def _weigh(a, b, i):
    return a[i] * b[i % b.shape[0]]


@nb.njit(inline="always")
def _store(out, pair, i, v):
    out[i] = v + pair[0][0] - pair[1][0]


def _loop(a, b, out, n):
    pair = (a, b)
    acc = 0.0
    for t in range(n):
        i = t % a.shape[0]
        if a[i] > 0.5:
            acc += _weigh(a, b, i)
        else:
            acc -= _weigh(b, a, i)
            if acc < -3.0:
                acc = 0.0
        _store(out, pair, i, acc)
    return acc


def test_the_copies_found_are_numbas_own_restricted_to_counted_values():
    nb.njit(pipeline_class=_Comparing)(_loop)(np.ones(4), np.ones(3), np.zeros(4), 5)
    assert SEEN["array copies"] > 0  # the inlined calls bound their array arguments to copies
    assert SEEN["hevo"] == SEEN["numba"]
    assert any(SEEN["hevo"].values())


def test_propagated_the_copies_are_gone_and_the_results_the_same():
    rng = np.random.default_rng(1)
    a, b = rng.random(7), rng.random(5)
    plain, out_plain = nb.njit(_loop), np.zeros(7)
    kernel, out_kernel = nb.njit(pipeline_class=CopyPropagating)(_loop), np.zeros(7)
    assert plain(a, b, out_plain, 50) == kernel(a, b, out_kernel, 50)
    np.testing.assert_array_equal(out_plain, out_kernel)
    nb.njit(pipeline_class=_Comparing)(_loop)(a, b, np.zeros(7), 5)
    nb.njit(pipeline_class=_Propagating)(_loop)(a, b, np.zeros(7), 5)
    assert SEEN["array copies"] >= 5 and SEEN["array copies after"] == 0
