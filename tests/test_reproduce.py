"""The reproduction tool runs end to end at its smoke scale and writes a report with its pictures."""

import json
import re
import subprocess
import sys
from pathlib import Path

from hevo.tree import load_tree

ROOT = Path(__file__).resolve().parents[1]


def test_reproduce_smoke_scale_writes_report_and_images(tmp_path):
    report = tmp_path / "reproduction.md"
    images = tmp_path / "img"
    subprocess.run(
        [sys.executable, str(ROOT / "tools" / "reproduce.py"), "--scale", "smoke", "--report", str(report),
         "--images", str(images), "--work", str(tmp_path / "work")],
        check=True, capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    text = report.read_text()
    for name in ("tmaze-hybrid", "rescue", "monolithic", "cleaning"):
        assert f"## {name}" in text
        for pic in ("fitness", "solve-rates", "trajectories"):
            assert (images / f"{name}-{pic}.png").stat().st_size > 1000
    assert (images / "cleaning-cleaning.png").exists()
    assert "Monolithic against hierarchical: monolithic and rescue" in text
    summary = json.loads(report.with_suffix(".json").read_text())
    assert 0.0 <= summary["rescue"]["completed"] <= 1.0
    doc = (ROOT / "docs" / "results.md").read_text()
    example = json.loads(re.search(r"`docs/reproduction.json`.*?```json\n(.*?)```", doc, re.S).group(1))
    figures = example.pop("figures")  # the paper's figures, each judged by its rule
    assert [set(f) for f in figures] == [set(f) for f in summary["figures"][: len(figures)]]
    assert {f["reproduced"] for f in summary["figures"]} <= {"yes", "no", "not yet", "—"}
    assert "## The paper's figures" in text and text.index("## The paper's figures") < text.index("## rescue")
    for name, part in example.items():  # the documented summary has the keys a real run writes
        assert set(part) == set(summary[name])
        for row in part["rows"]:  # an evolved node's row, or a preprogrammed / reference node's
            real = next(r for r in summary[name]["rows"] if ("best" in r) == ("best" in row))
            assert set(row) == set(real)
    shares = summary["rescue"]["child_shares"]
    rescue = load_tree(ROOT / "examples/rescue/tree.yaml")
    arbitrators = {n for n in rescue.order() if getattr(rescue.nodes[n], "kind", "") == "evolved-arbitrator"}
    assert set(shares) == arbitrators
    assert set(shares["rescue"]) == set(rescue.nodes["rescue"].children)
    assert abs(sum(shares["rescue"].values()) - 1.0) < 1e-9
    assert set(summary["cleaning"]["fitness_by_config"]) == {"random", "1:0", "3:1", "1:1", "1:3", "0:1"}
    assert (tmp_path / "work" / "reproduce-smoke" / "rescue" / "trained" / "rescue.json").exists()


def test_a_tree_still_being_evolved_is_reported_as_far_as_it_is_done(tmp_path):
    report = tmp_path / "reproduction.md"
    subprocess.run(
        [sys.executable, str(ROOT / "tools" / "reproduce.py"), "--scale", "smoke", "--no-evolve", "--experiments",
         "tmaze-fig6", "--report", str(report), "--images", str(tmp_path / "img"), "--work", str(tmp_path / "w")],
        check=True, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    text = report.read_text()
    assert "| solve-maze | evolved-arbitrator | missing: not started |" in text
    assert "still being evolved" in text and "| turn-left | preprogrammed | turn-left |" in text
    assert json.loads(report.with_suffix(".json").read_text())["tmaze-fig6"]["deviations"] == {}


def test_hevo_plot_draws_a_trees_runs_and_one_run_directory(tmp_path):
    from click.testing import CliRunner

    from hevo.cli import main

    out = tmp_path / "fig" / "rescue.png"
    r = CliRunner().invoke(main, ["plot", str(ROOT / "examples/rescue/tree.yaml"), "--out", str(out)])
    assert r.exit_code == 0, r.output
    for p in (out, out.with_name("rescue-spread.png")):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 5000
    node = tmp_path / "node.yaml"
    node.write_text((ROOT / "examples/primitives/turn-left.yaml").read_text())
    run = tmp_path / "run"
    small = ["--runs", "1", "--generations", "2", "--population", "6", "--samples", "2"]
    assert CliRunner().invoke(main, ["evolve", str(node), "--out", str(run), *small]).exit_code == 0
    r = CliRunner().invoke(main, ["plot", str(run), "--out", str(tmp_path / "run.png")])
    assert r.exit_code == 0 and (tmp_path / "run.png").stat().st_size > 5000, r.output
    r = CliRunner().invoke(main, ["plot", str(tmp_path), "--out", str(tmp_path / "x.png")])
    assert r.exit_code == 2 and "no node.json here" in r.output and "Traceback" not in r.output


def test_the_algorithm_comparison_runs_and_the_report_shows_it(tmp_path):
    out, images = tmp_path / "comparison.json", tmp_path / "img"
    subprocess.run(
        [sys.executable, str(ROOT / "tools" / "compare_algorithms.py"), "--runs", "2", "--generations", "2",
         "--population", "8", "--samples", "2", "--posteval", "1", "--subjects", "turn-left", "--work",
         str(tmp_path / "w"), "--out", str(out), "--images", str(images)],
        check=True, capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    data = json.loads(out.read_text())["turn-left"]
    doc = (ROOT / "docs" / "results.md").read_text()
    example = json.loads(re.search(r"`docs/comparison.json`.*?```json\n(.*?)```", doc, re.S).group(1))["turn-left"]
    assert set(example) == set(data) and set(example["budget"]) == set(data["budget"])
    assert set(example["algorithms"]["neat"]) == set(data["algorithms"]["neat"])  # the documented keys, all of them
    assert set(data["algorithms"]) == {"ga", "cmaes", "neat", "novelty"}
    for a in data["algorithms"].values():
        assert len(a["fresh_solve_rate"]) == 2 and len(a["history_best"][0]) == 2 and a["control_cycles"] > 0
    assert (images / "comparison-turn-left-solve-rates.png").stat().st_size > 1000
    report = tmp_path / "reproduction.md"
    subprocess.run(
        [sys.executable, str(ROOT / "tools" / "reproduce.py"), "--no-evolve", "--experiments", "tmaze-fig6",
         "--report", str(report), "--images", str(images), "--comparison", str(out)],
        check=True, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    text = report.read_text()
    assert "## Node algorithms side by side" in text and "| neat |" in text


def test_fixed_vs_float_counts_the_samples_that_ended_differently():
    """tools/fixed_vs_float.py on the shipped Fig. 6 tree: both arithmetics on the same fresh samples, and the
    difference in solve rates is exactly what the samples solved by one arithmetic only make."""
    run = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "fixed_vs_float.py"), "--samples", "10", "--json",
         str(ROOT / "examples" / "tmaze-fig6" / "tree.yaml")],
        check=True, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    row = json.loads(run.stdout.strip().splitlines()[-1])
    assert row["tree"] == "tmaze-fig6" and row["samples"] == 40  # 10 per light configuration
    assert 0.5 < row["float"] <= 1.0 and 0.5 < row["fixed"] <= 1.0
    n = row["samples"]
    assert round((row["fixed"] - row["float"]) * n) == row["only_fixed"] - row["only_float"]


def test_a_paper_figure_is_reproduced_only_when_its_rule_holds():
    from tools.reproduce import figures_section

    def verdict(rates: list[float], fresh: float) -> str:
        row = {"node": "rescue", "best": max(rates), "fresh": fresh, "mean": sum(rates) / len(rates), "sd": 0.1,
               "runs": len(rates), "above80": 0, "run_solve_rates": rates}  # fmt: skip
        return figures_section({"rescue-fig4": {"rows": [row]}})[1][0]["reproduced"]

    assert verdict([0.95] * 7 + [0.5] * 3, fresh=0.94) == "yes"
    assert verdict([0.95] * 6 + [0.5] * 4, fresh=0.95) == "no"  # one run short of the paper's seven
    assert verdict([0.95] * 10, fresh=0.93) == "no"  # best on fresh samples under the paper's 94 %
    evolving = {"rescue-fig4": {"rows": [{"node": "rescue", "kind": "evolved-arbitrator", "detail": "missing: x"}]}}
    figures = figures_section(evolving)[1]
    assert figures[0]["reproduced"] == "not yet" and figures[0]["measured"] == "missing: x"
    assert {f["reproduced"] for f in figures[1:]} == {"—"}  # the other trees are not in this summary


def test_the_cleaning_figure_is_judged_on_random_dust_rates_as_the_paper_measured_it():
    """The paper's 28 ± 8 spots and 2.86 crossings come from its evolutionary runs, whose dust rate is drawn per
    sample; the fixed rates of Fig. 9 are another measurement and cannot reproduce them."""
    from tools.reproduce import figures_section

    def figure(row: dict, part: dict) -> dict:
        row = {"node": "main", "best": 1.0, "mean_fitness": 20.0, **row}
        found = figures_section({"cleaning-fig8": {"rows": [row], **part}})[1]
        return next(f for f in found if f["tree"] == "cleaning-fig8")

    good = figure({"mean_fitness_random": 28.4}, {"crossings": 1.0, "crossings_random": 3.1})
    assert good["reproduced"] == "yes" and "28.4 spots" in good["measured"] and "3.10 crossings" in good["measured"]
    assert figure({"mean_fitness_random": 27.9}, {"crossings_random": 3.1})["reproduced"] == "no"
    assert figure({"mean_fitness_random": 28.4}, {"crossings_random": 2.5})["reproduced"] == "no"
    fixed_only = figure({"mean_fitness_random": None}, {"crossings": 3.0})
    assert fixed_only["reproduced"] == "no" and "fixed dust rates only" in fixed_only["measured"]


def test_a_push_button_charged_other_than_the_papers_time_is_a_listed_deviation():
    from tools.reproduce import deviations

    free = deviations(load_tree(ROOT / "examples/cleaning-fig8-free-press/tree.yaml"))
    assert free == {"push-button": {"duration": 1, "duration_near_wall": 1}}
    assert "push-button" not in deviations(load_tree(ROOT / "examples/cleaning-fig8/tree.yaml"))
