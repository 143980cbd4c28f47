"""The compiled-kernel cache is keyed by the sources, so an edit to an inlined module cannot be served stale."""

import os

import pytest

from hevo.sim.jitopts import numba_cache_dir


def test_the_cache_directory_changes_with_any_source(tmp_path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "a.py").write_text("x = 1\n")
    (tmp_path / "pkg" / "b.py").write_text("y = 2\n")
    before = numba_cache_dir((tmp_path / "pkg",))
    assert numba_cache_dir((tmp_path / "pkg",)) == before
    (tmp_path / "pkg" / "b.py").write_text("y = 3\n")
    assert numba_cache_dir((tmp_path / "pkg",)) != before


def test_hevo_kernels_cache_under_the_hash_of_its_sources():
    from hevo.controller.ctrnn import ctrnn_step
    from hevo.controller.fixed_nb import fixed_step

    if os.environ.get("NUMBA_CACHE_DIR"):
        pytest.skip("NUMBA_CACHE_DIR is set: the user's directory wins")
    for kernel in (ctrnn_step, fixed_step):
        assert kernel._cache._cache_path.startswith(str(numba_cache_dir()))
