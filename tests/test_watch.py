"""`hevo watch` and `hevo replay --html`: self-contained pages, checked in a real headless browser (Debian's
chromium and chromedriver, driven by selenium): the page loads with no console error and its frames advance."""

from __future__ import annotations

import json
import re
import shutil
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import require_browser

from hevo.cli import main

ROOT = Path(__file__).resolve().parents[1]
HYBRID = ROOT / "examples" / "tmaze-hybrid" / "tree.yaml"
CLEANING = ROOT / "examples" / "cleaning" / "tree.yaml"


def _page_data(html: str) -> dict:
    return json.loads(re.search(r"const D = (\{.*?\});\n", html, re.S).group(1))


def test_watch_writes_one_self_contained_page(tmp_path):
    out = tmp_path / "episode.html"
    r = CliRunner().invoke(main, ["watch", str(HYBRID), "--config", "2", "--out", str(out)])
    assert r.exit_code == 0, r.output
    html = out.read_text()
    assert "http://" not in html and "https://" not in html, "the page must need no network"
    d = _page_data(html)
    n = len(d["poses"])
    assert n == len(d["sensors"]) == len(d["active"]) and n > 50
    assert d["rects"] and len(d["lights"]) == 2 and set(d["primitives"]) <= {
        "solve-maze/follow-wall", "solve-maze/turn-left", "solve-maze/turn-right"}  # fmt: skip
    assert d["read"] == [0, 1, 2, 3, 4, 5]


def test_a_two_rooms_page_shows_the_doors_buttons_and_dust(tmp_path):
    out = tmp_path / "rooms.html"
    r = CliRunner().invoke(main, ["watch", str(CLEANING), "--config", "3", "--out", str(out)])
    assert r.exit_code == 0, r.output
    d = _page_data(out.read_text())
    n = len(d["poses"])
    assert len(d["doors"]) == 2 and len(d["buttons"]) == 2
    assert len(d["doors_open"]) == n and set(d["doors_open"]) <= {0, 1}
    on_floor = [len(s) for s in d["spots"]]
    assert len(on_floor) == n and on_floor[0] == 1 and max(on_floor) <= 5
    # a spot appears every 10 s while fewer than five are down, and goes when cleaned
    assert sum(d["spots"][k + 1] != d["spots"][k] for k in range(n - 1)) >= 3


def test_watch_bad_input_is_a_clear_error(tmp_path):
    for args, msg in ((["--node", "turn-left"], "expected an evolved node"), (["--config", "9"], "--config 9"),
                      (["--task", "nope"], "--task nope")):  # fmt: skip
        r = CliRunner().invoke(main, ["watch", str(HYBRID), *args, "--out", str(tmp_path / "x.html")])
        assert r.exit_code == 2 and msg in r.output and "Traceback" not in r.output


@pytest.fixture(scope="module")
def browser():
    require_browser()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = shutil.which("chromium")
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"):  # fmt: skip
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)
    yield driver
    driver.quit()


def _plays(driver, page: Path) -> None:
    from selenium.webdriver.common.by import By

    driver.get(page.as_uri())
    frame = driver.find_element(By.ID, "frame")
    assert frame.get_attribute("data-frame") == "0"
    driver.find_element(By.ID, "play").click()
    deadline = time.monotonic() + 10
    while int(frame.get_attribute("data-frame")) < 5 and time.monotonic() < deadline:
        time.sleep(0.2)
    assert int(frame.get_attribute("data-frame")) >= 5, "the frames did not advance"
    errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
    assert not errors, errors


def test_the_episode_page_plays_in_a_real_browser(browser, tmp_path):
    out = tmp_path / "episode.html"
    assert CliRunner().invoke(main, ["watch", str(HYBRID), "--out", str(out)]).exit_code == 0
    _plays(browser, out)


def test_a_two_rooms_page_plays_in_a_real_browser(browser, tmp_path):
    out = tmp_path / "rooms.html"
    assert CliRunner().invoke(main, ["watch", str(CLEANING), "--config", "3", "--out", str(out)]).exit_code == 0
    _plays(browser, out)


def test_an_offboard_log_replays_as_a_page_in_a_real_browser(browser, tmp_path):
    from test_offboard import logged_run

    _, log, _ = logged_run(tmp_path, 0.6)
    out = tmp_path / "run.html"
    r = CliRunner().invoke(main, ["replay", str(log), "--html", str(out)])
    assert r.exit_code == 0, r.output
    assert len(_page_data(out.read_text())["sensors"]) >= 10
    _plays(browser, out)


def test_the_documented_page_data_has_the_keys_a_page_embeds(tmp_path):
    doc = (ROOT / "docs" / "watch.md").read_text()
    documented = set(re.findall(r"`(\w+)`", doc.split("JSON object")[1]))
    out = tmp_path / "episode.html"
    assert CliRunner().invoke(main, ["watch", str(HYBRID), "--out", str(out)]).exit_code == 0
    keys = set(_page_data(out.read_text()))
    assert keys <= documented, keys - documented
