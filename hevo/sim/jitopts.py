"""Compiler options shared by every kernel, where their machine code is cached, and the small inlined helpers
(`unsigned`, `fmin`, `fmax`) that keep numba's indexing and builtins out of the kernels' loops.

fastmath without `nnan`/`ninf`: lets LLVM contract and reassociate arithmetic (the kernels stay deterministic
for a given build and input, independent of threads) while NaN tests still work.

The cache directory is set when hevo is imported (hevo/__init__.py imports this module first), before any
kernel is decorated.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
import numpy as np
from numba.core import ir_utils, types
from numba.core.compiler import CompilerBase, DefaultPassBuilder
from numba.core.compiler_machinery import FunctionPass, register_pass
from numba.core.typed_passes import NopythonRewrites

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


def _sources() -> tuple[Path, ...]:
    """hevo's package folder: every kernel and everything they inline (hevo.sim, hevo.controller) is in it."""
    return (Path(__file__).resolve().parents[1],)


_SOURCES = _sources()


def numba_cache_dir(sources: tuple[Path, ...] = _SOURCES) -> Path:
    """Where compiled kernels are cached: a directory named by a hash of every source they are built from.

    Numba's own cache checks only the timestamp of the file that defines a kernel, not of the functions it
    inlines from other modules (hevo.controller.program, hevo.controller.fixed_nb, ...): after such an edit it would
    serve stale machine code.  A new hash is a new, empty cache, so an edit anywhere recompiles."""
    digest = hashlib.sha256()
    for root in sources:
        for f in sorted(root.rglob("*.py")):
            digest.update(str(f.relative_to(root)).encode())
            digest.update(f.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "hevo" / "numba" / digest.hexdigest()[:16]


def _use_hashed_cache() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):  # a directory the user chose wins
        return
    path = numba_cache_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:  # no writable home: numba's own locations
        return
    numba.config.CACHE_DIR = str(path)


_use_hashed_cache()


@numba.njit(inline="always")
def unsigned(i: int) -> np.uint64:
    """An array index known to be non-negative.  Numba wraps a signed index round when it is negative; in a
    loop the vectoriser then loads through gathers, where an unsigned index gives it plain vector loads."""
    return np.uint64(i)


@numba.njit(inline="always")
def fmin(a, b):
    """Python's min(a, b), the same select (b if b < a else a), inlined.  Numba compiles the builtin min and max
    as calls to a separate function: in the IR step's loop over rays that was a call per ray and rectangle,
    which kept the loop from vectorising (docs/simulator.md, "Where a step goes")."""
    return b if b < a else a


@numba.njit(inline="always")
def fmax(a, b):
    """Python's max(a, b) (b if b > a else a), inlined: see fmin."""
    return b if b > a else a


def _counted(t) -> bool:
    """Whether numba keeps a reference count for a value of type t: arrays, and tuples holding them."""
    return isinstance(t, types.Array) or (isinstance(t, types.BaseTuple) and any(_counted(x) for x in t))


def counted_copies(blocks: dict, typemap: dict) -> dict:
    """The copies `a = b` of reference-counted values valid on entry to each block: numba's copy-propagation data
    flow (`ir_utils.copy_propagate`: in = the intersection of the predecessors' out, out = gen | (in - kill)),
    over those copies only and with the kill sets indexed by variable.  numba's own takes minutes on the
    episode kernel's 1 200 blocks: it tracks every copy, scalars too, and recomputes its sets by scanning them."""
    cfg = ir_utils.compute_cfg_from_blocks(blocks)
    entry = cfg.entry_point()
    every_gen, assigned = ir_utils.get_block_copies(blocks, typemap)
    for b, cs in every_gen.items():  # a block's copies assign their targets too
        assigned[b] = assigned[b] | {lhs for lhs, _ in cs}
    gen = {b: {c for c in cs if _counted(typemap[c[0]])} for b, cs in every_gen.items()}
    every = set().union(*gen.values())
    mentions: dict[str, set] = {}
    for c in every:
        for v in c:
            mentions.setdefault(v, set()).add(c)
    kill = {b: set().union(*(mentions.get(v, ()) for v in assigned[b])) for b in blocks}
    in_cp = {b: set(every) for b in blocks}
    in_cp[entry] = set()
    out = {b: gen[b] | (in_cp[b] - kill[b]) for b in blocks}
    out[entry] = gen[entry]
    changed = True
    while changed:
        changed = False
        for b in blocks:
            if b == entry:
                continue
            preds = [p for p, _ in cfg.predecessors(b)]
            new_in = set.intersection(*(out[p] for p in preds)) if preds else set()
            new_out = gen[b] | (new_in - kill[b])
            if new_in != in_cp[b] or new_out != out[b]:
                in_cp[b], out[b], changed = new_in, new_out, True
    return in_cp


@register_pass(mutates_CFG=True, analysis_only=False)
class PropagateCopies(FunctionPass):
    """Copy propagation and dead-code removal for reference-counted values, on a typed kernel.

    Inlining a function (`inline="always"`) binds each argument to a new variable; for an array that is a
    reference count taken and dropped, an atomic add each, every time the inlined code runs, and the episode
    loop's step inlines about fifty array arguments (docs/simulator.md, "Speed").  numba's parfor passes remove
    such copies (`ir_utils.simplify`); this pass does the same for the copies that carry counts."""

    _name = "hevo_propagate_copies"

    def __init__(self) -> None:
        FunctionPass.__init__(self)

    def run_pass(self, state) -> bool:
        func_ir, typemap = state.func_ir, state.typemap
        in_cp = counted_copies(func_ir.blocks, typemap)
        names = ir_utils.get_name_var_table(func_ir.blocks)
        saved = ir_utils.apply_copy_propagate(func_ir.blocks, in_cp, names, typemap, state.calltypes)
        ir_utils.restore_copy_var_names(func_ir.blocks, saved, typemap)
        ir_utils.remove_dead(func_ir.blocks, func_ir.arg_names, func_ir, typemap)
        func_ir.blocks = ir_utils.simplify_CFG(func_ir.blocks)
        return True


class CopyPropagating(CompilerBase):
    """numba's nopython pipeline with `PropagateCopies` after its typed rewrites: the episode kernel's."""

    def define_pipelines(self):
        pm = DefaultPassBuilder.define_nopython_pipeline(self.state)
        pm.add_pass_after(PropagateCopies, NopythonRewrites)
        pm.finalize()
        return [pm]
