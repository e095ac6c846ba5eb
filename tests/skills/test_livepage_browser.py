"""The live page in a real browser: Debian's headless Chromium, driven by Selenium through its executable path.

A short simulated ``dream-bt run --viz`` (the simulator with scripted skill leaves) is watched live: the page
loads, node statuses change as the run goes, the map canvas draws the memory's maps. Then ``dream-bt view``
replays the finished run and its timeline scrubs: the tree and the map follow the scrubbed time. A screenshot of
the tree and the map is kept in ``tests/artifacts/`` (and pytest's temporary folder).
"""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from cli_helpers import cli_env, write_skill_rules

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"

if not (CHROMIUM.exists() and CHROMEDRIVER.exists()):
    pytest.skip(
        "Debian's chromium and chromium-driver are not installed (scripts/setup.sh --dev installs them)",
        allow_module_level=True,
    )
webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed (the dev extra has it)")

#: How many colours the map canvas shows, once a map was drawn (0 before).
COLOURS_JS = """if (!window.dreamBT.map) return 0; const c = document.getElementById('map');
const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; const s = new Set();
for (let i = 0; i < d.length; i += 4) s.add(d[i] << 16 | d[i + 1] << 8 | d[i + 2]); return s.size > 3 ? s.size : 0;"""
LAST_JS = "return document.querySelector(`#tree .node[data-path='${arguments[0]}']`).dataset.last"
STATUSES_JS = "return Object.fromEntries([...document.querySelectorAll('#tree .node')].map(g => [g.dataset.path, g.dataset.status]))"  # noqa: E501


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--window-size=1500,950",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=str(CHROMEDRIVER)), options=options)
    driver.set_page_load_timeout(30)
    yield driver
    driver.quit()


def _start(*args: str) -> tuple[subprocess.Popen[str], str]:
    """Start ``dream-bt ARGS`` and return it with the page's address, read from its error output."""
    process = subprocess.Popen(
        [sys.executable, "-m", "dream_bt.app", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=cli_env(),
    )
    assert process.stderr is not None
    deadline = time.monotonic() + 60
    seen = []
    while time.monotonic() < deadline:
        line = process.stderr.readline()
        seen.append(line)
        found = re.search(r"(http://127\.0\.0\.1:\d+/)", line)
        if found:
            return process, found.group(1)
        if not line and process.poll() is not None:
            break
    process.kill()
    raise AssertionError(f"no address from dream-bt {' '.join(args)}: {''.join(seen)}")


def _wait(what: str, condition: Callable[[], Any], timeout: float = 40.0) -> Any:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def _leaf(statuses: dict[str, str], name: str) -> str:
    return next(path for path in statuses if path.rsplit("/", 1)[-1] == name)


def test_a_simulated_run_updates_the_page_and_its_timeline_scrubs_afterwards(browser: Any, tmp_path: Path) -> None:
    # The skill leaves are scripted (each runs for a second or so): the simulator, the memory and the page are real.
    rules = write_skill_rules(tmp_path / "rules.yaml", Navigate="R" * 10 + "S", Pickup="R" * 8 + "S", Place="RRRRS")
    run_dir = tmp_path / "run"
    run, url = _start(
        "run", "put the orange into the green bowl", "--viz", "--port", "0", "--realtime", "--quiet",
        "--mock", str(rules), "--run-dir", str(run_dir), "--no-rgbd", "--max-time", "60",
    )  # fmt: skip
    try:
        browser.get(url)
        _wait("the page", lambda: browser.execute_script("return document.body.dataset.ready") == "1")
        navigate = _leaf(browser.execute_script(STATUSES_JS), "navigate")
        seen: set[str] = set()

        def navigate_done() -> bool:
            seen.add(browser.execute_script(STATUSES_JS)[navigate])
            last = browser.execute_script(LAST_JS, navigate)  # its last status, once its sequence reset it
            return "RUNNING" in seen and (last == "SUCCESS" or "SUCCESS" in seen)

        # The page saw the leaf running, live, and then its result.
        _wait("the navigate leaf to run and succeed", navigate_done)
        # The map canvas draws the memory's maps: the floor, the obstacles, the frontier, the robot (not blank).
        colours = _wait("the map", lambda: browser.execute_script(COLOURS_JS))
        assert colours > 3 and int(browser.find_element("id", "map").get_attribute("data-frames")) >= 1
        _wait("the result", lambda: browser.execute_script("return document.body.dataset.finished") == "1")
        assert "SUCCESS" in browser.find_element("id", "result").text
        shot = tmp_path / "livepage.png"
        browser.save_screenshot(str(shot))
        ARTIFACTS.mkdir(exist_ok=True)
        shutil.copy(shot, ARTIFACTS / "livepage-run.png")
        assert run.wait(30) == 0
    finally:
        if run.poll() is None:
            run.kill()
    _scrub_the_finished_run(browser, run_dir, tmp_path)


def _scrub_the_finished_run(browser: Any, run_dir: Path, tmp_path: Path) -> None:
    view, url = _start("view", str(run_dir), "--port", "0")
    try:
        browser.get(url)
        _wait("the replay", lambda: browser.execute_script("return document.body.dataset.ready") == "1")
        assert browser.find_element("id", "mode").text.lower() == "replay"
        end = float(browser.find_element("id", "timeline").get_attribute("max"))
        navigate = _leaf(browser.execute_script(STATUSES_JS), "navigate")

        def scrub(t: float) -> dict[str, str]:
            browser.execute_script(
                "const s = document.getElementById('timeline'); s.value = arguments[0];"
                "s.dispatchEvent(new Event('input'));",
                t,
            )
            return dict(browser.execute_script(STATUSES_JS))

        first = browser.execute_script(
            "return window.dreamBT.events.find(e => e.node === arguments[0] && e.to === 'RUNNING').t", navigate
        )
        during = scrub(first + 0.05)
        assert during[navigate] == "RUNNING"
        assert browser.find_element("id", "timeline-label").text == f"{first + 0.05:.1f} s"
        _wait("the map at that time", lambda: browser.find_element("id", "map-time").text)
        map_time = float(browser.find_element("id", "map-time").text.split("=")[1].split()[0])
        assert map_time <= first + 0.05  # the snapshot from before the scrubbed time
        after = scrub(end)
        assert after[navigate] != "RUNNING" and after != during
        browser.save_screenshot(str(tmp_path / "replay.png"))
        shutil.copy(tmp_path / "replay.png", ARTIFACTS / "livepage-replay.png")
    finally:
        view.send_signal(signal.SIGINT)
        assert view.wait(15) == 0
