"""`hevo export`: generated C and a footprint measured with the cross compilers; the budget check and the
off-board fallback; clear errors for bad input."""

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from test_tree import TREE, write

from codegen.harness import available
from hevo.cli import EXIT_DOES_NOT_FIT, main
from hevo.pipeline import evolve_tree
from hevo.tree import load_tree

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    d = tmp_path_factory.mktemp("export")
    p = write(d, TREE)
    evolve_tree(load_tree(p))
    return p


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.mark.skipif(not available("avr"), reason="no AVR toolchain")
def test_export_writes_c_and_a_measured_footprint(trained, tmp_path):
    r = run("export", "--target", "epuck", trained, "--out", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output.strip().splitlines()[-1])
    assert (tmp_path / "hevo_small.c").exists() and (tmp_path / "hevo_small.h").exists()
    assert rep["fits"] and 0 < rep["ram_bytes"] <= rep["ram_budget"] == 2048
    assert rep["ram_bytes"] == rep["data_bytes"] + rep["bss_bytes"] + rep["stack_bytes"]
    assert rep["flash_bytes"] > 1000 and rep["cycles_per_step"] > 0 and rep["step_ms_on_epuck1"] < 10
    assert [n["node"] for n in rep["nodes"]] == ["top", "top/left", "top/fw", "top/back", "top/back/left",
                                                 "top/back/tr"]  # fmt: skip
    assert json.loads((tmp_path / "footprint.json").read_text())["ram_bytes"] == rep["ram_bytes"]
    # the documented report has the same keys
    doc = json.loads(re.search(r"```json\n(.*?)```", (ROOT / "docs" / "footprint.md").read_text(), re.S).group(1))
    assert set(doc) == set(rep) and set(doc["nodes"][0]) == set(rep["nodes"][0])


@pytest.mark.skipif(not available("cm4"), reason="no ARM toolchain")
def test_export_for_the_epuck2(trained, tmp_path):
    r = run("export", trained, "--robot", "epuck2", "--out", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output.strip().splitlines()[-1])
    assert rep["robot"] == "epuck2" and rep["ram_budget"] == 65536 and rep["cycles_per_step"] is None


@pytest.mark.skipif(not available("avr"), reason="no AVR toolchain")
def test_a_tree_over_the_budget_falls_back_to_off_board(trained, tmp_path):
    r = run("export", trained, "--out", tmp_path, "--ram-budget", 64, "--no-cycles")
    assert r.exit_code == EXIT_DOES_NOT_FIT, r.output
    assert "does not fit" in r.output and "RAM" in r.output and "budget 64 B" in r.output
    off = json.loads((tmp_path / "offboard.json").read_text())
    assert off["protocol"] == "epuck1-binary" and off["tree"].endswith("tree.yaml")


def test_bad_export_inputs_are_clear_errors(tmp_path, trained):
    p = write(tmp_path, TREE)  # nothing evolved here
    r = run("export", p, "--out", tmp_path / "o")
    assert r.exit_code == 2 and "cannot export before every node is trained" in r.output
    assert "left (missing)" in r.output
    for args, msg in ((["--target", "pic"], "--target pic: expected epuck"),
                      (["--robot", "epuck3"], "--robot epuck3: expected one of epuck1, epuck2"),
                      (["--ram-budget", "0"], "--ram-budget must be")):  # fmt: skip
        r = run("export", trained, *args)
        assert r.exit_code == 2 and msg in r.output and "Traceback" not in r.output


@pytest.mark.skipif(not (available("avr") and available("cm4")), reason="no cross toolchains")
def test_make_firmware_builds_every_target_from_an_export(trained, tmp_path):
    import subprocess

    r = run("export", trained, "--out", tmp_path / "gen", "--no-cycles")
    assert r.exit_code == 0, r.output
    res = subprocess.run(["make", "-C", str(ROOT / "firmware"), f"GEN={tmp_path / 'gen'}", f"BUILD={tmp_path / 'b'}"],
                         capture_output=True, text=True, timeout=600)  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    for f in ("equiv-host", "firmware-atmega2560.elf", "equiv-avr.elf", "firmware-epuck2-footprint.elf"):
        assert (tmp_path / "b" / f).exists()
    assert "both HALs compile against the documented library API" in res.stdout
    assert "XC16= not given" in res.stdout
    # without an export the firmware build says what to do
    res = subprocess.run(["make", "-C", str(ROOT / "firmware"), f"GEN={tmp_path / 'none'}"], capture_output=True,
                         text=True, timeout=60)  # fmt: skip
    assert res.returncode != 0 and "run hevo export first" in res.stdout
