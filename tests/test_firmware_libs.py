"""The firmware against the real robot libraries (tools/check_firmware.py, docs/firmware.md).

The link-list analysis is tested here on small C files; the builds against the libraries run when
HEVO_EPUCK1_LIB and HEVO_EPUCK2_LIB name checkouts of them (CI has no network to fetch them)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tools.check_firmware import Report, check_link_list, functions

ROOT = Path(__file__).resolve().parents[1]


def test_functions_finds_definitions_variables_and_uses():
    src = """
    int a; int b[3] = {1, 2}; unsigned int p = 0, q; extern int centre; static int hidden;
    int proto(void);
    /* void commented(void) { } */
    void __attribute__((interrupt, auto_psv))
     _T2Interrupt(void)
    {
        if (a) { go(a); }
        for (;;) { stop("x(y)"); }
    }
    """
    defined, used = functions(src)
    assert defined == {"a", "b", "p", "q", "_T2Interrupt"}
    assert used == {"go", "stop", "centre"}


def _lib(tmp: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).write_text(text)
    return tmp


def test_link_list_catches_missing_duplicate_and_left_out(tmp_path):
    lib = _lib(tmp_path / "library", {
        "motors/fast.c": "void e_set_speed(int s) { helper(); }\n",
        "motors/slow.c": "void e_set_speed(int s) { }\n",
        "util/helper.c": "int shared; void helper(void) { }\n",
        "adc/scan.c": "extern int shared; void e_init_scan(void) { }\n",
    })  # fmt: skip
    hal = tmp_path / "hal.c"
    hal.write_text("void hal_init(void) { e_set_speed(0); e_init_scan(); }\n")
    listed = [lib / "motors/fast.c", lib / "motors/slow.c", lib / "adc/scan.c"]
    r = Report()
    check_link_list(hal, listed, lib, r)
    assert r.defined_twice == {"e_set_speed": ["motors/fast.c", "motors/slow.c"]}
    assert r.left_out == {"helper": "util/helper.c", "shared": "util/helper.c"}
    r = Report()
    check_link_list(hal, [lib / "motors/fast.c", lib / "util/helper.c"], lib, r)
    assert any("e_init_scan" in e and "adc/scan.c" in e for e in r.errors)
    r = Report()
    check_link_list(hal, [lib / "motors/fast.c", lib / "util/helper.c", lib / "adc/scan.c"], lib, r)
    assert r.errors == [] and r.hal_calls == {"e_set_speed": "motors/fast.c", "e_init_scan": "adc/scan.c"}


LIB1, LIB2 = os.environ.get("HEVO_EPUCK1_LIB"), os.environ.get("HEVO_EPUCK2_LIB")


@pytest.mark.skipif(not (LIB1 and LIB2), reason="HEVO_EPUCK1_LIB / HEVO_EPUCK2_LIB not set: no library checkouts")
def test_firmware_builds_against_the_real_libraries():
    cmd = [sys.executable, str(ROOT / "tools/check_firmware.py"), "--epuck1", LIB1, "--epuck2", LIB2, "--json"]
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    assert '"all_adc": 0' in out.stdout and "hevo.elf" in out.stdout
