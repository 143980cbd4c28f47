"""`hevo export`: generated C and a footprint measured with the cross compilers; the budget check and the
off-board fallback; clear errors for bad input."""

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import require
from test_tree import TREE, write

from hevo.cli import main
from hevo.exits import ExitCode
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


def test_export_writes_c_and_a_measured_footprint(trained, tmp_path):
    require("avr")
    r = run("export", "--target", "epuck", trained, "--out", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output.strip().splitlines()[-1])
    assert (tmp_path / "hevo_small.c").exists() and (tmp_path / "hevo_small.h").exists()
    assert rep["fits"] and 0 < rep["ram_bytes"] <= rep["ram_budget"] == 2048
    assert rep["ram_bytes"] == rep["data_bytes"] + rep["bss_bytes"] + rep["stack_bytes"]
    assert rep["stack_bytes"] >= rep["stack_painted_bytes"] > 16 + 3  # measured: at least a return address
    assert (tmp_path / "hevo_runtime.h").read_text() == (ROOT / "firmware" / "hevo_runtime.h").read_text()
    assert rep["flash_bytes"] > 1000 and rep["cycles_per_step"] > 0 and rep["step_ms_on_epuck1"] < 10
    assert [n["node"] for n in rep["nodes"]] == ["top", "top/left", "top/fw", "top/back", "top/back/left",
                                                 "top/back/tr"]  # fmt: skip
    assert json.loads((tmp_path / "footprint.json").read_text())["ram_bytes"] == rep["ram_bytes"]
    # the documented report has the same keys
    doc = json.loads(re.search(r"```json\n(.*?)```", (ROOT / "docs" / "footprint.md").read_text(), re.S).group(1))
    assert set(doc) == set(rep) and set(doc["nodes"][0]) == set(rep["nodes"][0])


def test_export_for_the_epuck2(trained, tmp_path):
    require("cm4")
    r = run("export", trained, "--robot", "epuck2", "--out", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output.strip().splitlines()[-1])
    assert rep["robot"] == "epuck2" and rep["ram_budget"] == 65536 and rep["cycles_per_step"] is None


def test_a_tree_over_the_budget_falls_back_to_off_board(trained, tmp_path):
    require("avr")
    r = run("export", trained, "--out", tmp_path, "--ram-budget", 64, "--no-cycles")
    assert r.exit_code == ExitCode.DOES_NOT_FIT, r.output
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


def test_make_firmware_builds_every_target_from_an_export(trained, tmp_path):
    require("avr", "cm4")
    import subprocess

    r = run("export", trained, "--out", tmp_path / "gen", "--no-cycles")
    assert r.exit_code == 0, r.output
    res = subprocess.run(["make", "-C", str(ROOT / "firmware"), f"GEN={tmp_path / 'gen'}", f"BUILD={tmp_path / 'b'}"],
                         capture_output=True, text=True, timeout=600)  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    for f in ("equiv-host", "firmware-atmega2560.elf", "equiv-avr.elf", "firmware-epuck2-footprint.elf"):
        assert (tmp_path / "b" / f).exists()
    assert "XC16= not given" in res.stdout and "EPUCK2_LIB= not given" in res.stdout
    # the HALs are checked against the real libraries only (tools/check_firmware.py): never against copies
    res = subprocess.run(["make", "-C", str(ROOT / "firmware"), "check-hal", f"GEN={tmp_path / 'gen'}",
                          f"BUILD={tmp_path / 'b'}"], capture_output=True, text=True, timeout=60)  # fmt: skip
    assert res.returncode != 0 and "check-hal needs EPUCK1_LIB=DIR" in res.stdout
    assert not list((ROOT / "firmware").rglob("e_*.h")), "a copy of an e-puck library header"
    # without an export the firmware build says what to do
    res = subprocess.run(["make", "-C", str(ROOT / "firmware"), f"GEN={tmp_path / 'none'}"], capture_output=True,
                         text=True, timeout=60)  # fmt: skip
    assert res.returncode != 0 and "run hevo export first" in res.stdout


def test_a_tree_reading_sensors_the_robot_lacks_is_refused():
    r = run("export", ROOT / "examples" / "cleaning" / "tree.yaml", "--out", "/nonexistent/never-written")
    assert r.exit_code == 2 and "which the e-puck has no sensor for" in r.output
    assert "dust_0" in r.output and "button_left" in r.output and "Traceback" not in r.output


def test_names_never_reach_the_c_as_code(tmp_path):
    from hevo.codegen.emit import c_comment

    assert "*/" not in c_comment("x */ int evil(void) { } /* y") and "\n" not in c_comment("a\nb")
    for kind in ("preprogrammed\n    behaviour: follow-wall", "reference\n    tree: other.yaml"):
        p = tmp_path / "t.yaml"
        p.write_text(f"tree: t\nroot: 'x */ int evil(void) {{ }} /* y'\nnodes:\n  'x */ int evil(void) {{ }} /* y':\n"
                     f"    kind: {kind}\n")  # fmt: skip
        r = run("status", p)
        assert r.exit_code == 2 and "expected a name of at most 64 letters" in r.output, r.output


def _genes(rng, a, b, c):
    from hevo.controller.ctrnn import Layout

    return rng.normal(0, 3, Layout(a, b, c).genome_length).clip(-10, 10)


def test_one_hidden_neuron_compiles_and_a_tree_too_big_for_16_bit_tables_falls_back(tmp_path):
    require("avr")
    import numpy as np

    from hevo.codegen.emit import generate
    from hevo.codegen.footprint import measure
    from hevo.controller.fixed import quantise
    from hevo.controller.program import KIND_ARBITRATOR, KIND_PRIMITIVE, Node, compile_program

    rng = np.random.default_rng(0)
    ir = [0, 1, 2, 3]
    kids = [Node(k, KIND_PRIMITIVE, ir, 1, params=_genes(rng, 4, 1, 2)) for k in ("a", "b")]
    fp = quantise(compile_program(Node("root", KIND_ARBITRATOR, ir, 1, params=_genes(rng, 4, 1, 2), children=kids)))
    generate(fp, "one", tmp_path / "one")
    assert measure(fp, tmp_path / "one", "hevo_one", "epuck1", 2048, cycles=False).fits
    every = list(range(17))
    kids = [Node(f"p{k}", KIND_PRIMITIVE, every, 64, params=_genes(rng, 17, 64, 2)) for k in range(8)]
    fp = quantise(compile_program(Node("root", KIND_ARBITRATOR, every, 64, params=_genes(rng, 17, 64, 8),
                                       children=kids)))  # fmt: skip
    generate(fp, "big", tmp_path / "big")
    rep = measure(fp, tmp_path / "big", "hevo_big", "epuck1", 2048)
    assert not rep.fits and "16-bit offsets" in rep.over[0] and rep.ram_bytes > 0
