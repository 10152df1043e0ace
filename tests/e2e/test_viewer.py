"""The replay page in a real headless browser (Debian's chromium, driven by Playwright)."""
from __future__ import annotations

import os
import shutil

import pytest

from buzzpy.replay.format import read_recording
from buzzpy.replay.page import build_page
from buzzpy.sim.arenas import ArenaSpec
from buzzpy.sim.runner import run_scenario
from buzzpy.sim.scenario import Scenario

MISSION = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "mission.bzz")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed (pip install playwright)")
pytestmark = [pytest.mark.skipif(CHROMIUM is None, reason="no chromium here (Debian: apt-get install chromium)"),
              pytest.mark.timeout(180)]
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def page_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("replay")
    scenario = Scenario(script=MISSION, arena=ArenaSpec("urban", 15, seed=2), guides=1, workers=3, seed=2,
                        time_limit_s=60.0, params={"workers_needed": 3})
    run_scenario(scenario, recording=str(folder / "m.bzr"), watch=("parent",))
    path = folder / "m.html"
    path.write_text(build_page(read_recording(str(folder / "m.bzr")), "test run"), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


@pytest.fixture
def page(browser, page_file):
    page = browser.new_page(viewport={"width": 1300, "height": 950})
    errors: list[str] = []
    page.on("pageerror", lambda err: errors.append(str(err)))
    page.goto(page_file.as_uri())
    page.wait_for_function("window.buzzpyViewer.ready", timeout=30_000)
    yield page
    assert errors == []
    page.close()


def test_the_page_shows_the_robot_count_and_the_outcome(page):
    assert page.inner_text("#robot-count") == "4 robots"
    outcome = page.inner_text("#outcome")
    assert outcome.startswith(("success", "failure"))


def test_clicking_a_robot_shows_its_variables_and_stepping_moves_it(page):
    page.evaluate("window.buzzpyViewer.player.seek(100)")
    x, y = page.evaluate("window.buzzpyViewer.robotOnPage(0)")      # the guide: it sets off at once
    page.mouse.click(x, y)
    assert page.inner_text("#robot-title") == "robot 0 (guide)"
    names = page.locator("#panel tr.watched td.name").all_inner_texts()
    assert names == ["state", "mission", "parent"]
    assert page.locator("#panel tr.watched td.value").nth(1).inner_text() == "search"
    before = page.inner_text("#robot-pose")
    for _ in range(20):
        page.click("#forward")
    assert page.get_attribute("body", "data-frame") == "120"
    assert page.inner_text("#robot-pose") != before
    page.keyboard.press("ArrowLeft")
    assert page.get_attribute("body", "data-frame") == "119"


TINTED = """() => {
    const c = document.getElementById('arena'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let tinted = 0;
    for (let k = 0; k < d.length; k += 4) if (d[k] !== d[k + 1] || d[k] !== d[k + 2]) tinted++;
    return tinted; }"""


def test_play_advances_and_the_map_layer_draws(page):
    page.select_option("#speed", "100")
    page.click("#play")
    page.wait_for_function("Number(document.body.dataset.frame) > 300", timeout=20_000)
    page.click("#play")
    # the button's label follows the player's state a frame later (a loaded machine is slower)
    page.wait_for_function("document.getElementById('play').innerText === 'play'", timeout=5_000)
    without_map = page.evaluate(TINTED)
    page.select_option("#map-layer", "all")          # the guide's known cells, tinted over the arena
    assert page.evaluate(TINTED) > without_map + 1000
