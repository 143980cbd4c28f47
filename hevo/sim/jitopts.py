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
from numba.core import ir_utils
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


@register_pass(mutates_CFG=True, analysis_only=False)
class PropagateCopies(FunctionPass):
    """Numba's copy propagation and dead-code removal (`ir_utils.simplify`, which its parfor passes run) on a
    typed kernel.  Inlining a function (`inline="always"`) binds each argument to a new variable; for an array
    that is a reference count taken and dropped, an atomic add each, every time the inlined code runs, and the
    episode loop's step inlines about fifty array arguments.  Propagated, the copies and their counts go."""

    _name = "hevo_propagate_copies"

    def __init__(self) -> None:
        FunctionPass.__init__(self)

    def run_pass(self, state) -> bool:
        ir_utils.simplify(state.func_ir, state.typemap, state.calltypes, state.metadata)
        return True


class CopyPropagating(CompilerBase):
    """numba's nopython pipeline with `PropagateCopies` after its typed rewrites: the episode kernel's."""

    def define_pipelines(self):
        pm = DefaultPassBuilder.define_nopython_pipeline(self.state)
        pm.add_pass_after(PropagateCopies, NopythonRewrites)
        pm.finalize()
        return [pm]
