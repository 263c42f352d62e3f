"""The HTML replay in a real headless Chromium (Debian's chromium + chromium-driver, driven by selenium).

Skips with a reason when the browser, its driver or selenium is absent; .ci/run installs them.
The browser is started offline (network emulation off, no background services), so the page
must draw from its inline data alone.
"""

from __future__ import annotations

import dataclasses
import io
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
DRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"

if not Path(CHROMIUM).exists() or not Path(DRIVER).exists():
    pytest.skip("headless browser tests need Debian's chromium and chromium-driver "
                "(apt-get install -y chromium chromium-driver)", allow_module_level=True)
webdriver = pytest.importorskip("selenium.webdriver", reason="browser tests need selenium (pip install selenium)")
from PIL import Image  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402

from vulturenav.planners import make_planner  # noqa: E402
from vulturenav.scenario import load_scenario  # noqa: E402
from vulturenav.sim import simulate  # noqa: E402
from vulturenav.viz.html import write_html_replay  # noqa: E402

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage", "--window-size=1300,1000")


@pytest.fixture(scope="module")
def browser():
    """A headless Chromium with a fresh profile and no network."""
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="vulturenav-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--user-data-dir={profile}")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=DRIVER), options=opts)
    driver.set_page_load_timeout(60)
    try:
        driver.execute_cdp_cmd("Network.enable", {})
        driver.execute_cdp_cmd("Network.emulateNetworkConditions", {
            "offline": True, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1})
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="module")
def replay_page(tmp_path_factory):
    """A replay of the two-moving-obstacles scenario (it has optimising steps and movers)."""
    scen = load_scenario("paper-dynamic-obstacles")
    ep = simulate(scen, make_planner("avoa"), seed=0)
    path = tmp_path_factory.mktemp("html") / "replay.html"
    write_html_replay(ep, scen, path)
    return path, ep


def _canvas_image(driver) -> np.ndarray:
    """A screenshot of the canvas element as an RGB array."""
    png = driver.find_element(By.ID, "scene").screenshot_as_png
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _severe_logs(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def test_replay_draws_the_scene_and_the_slider_changes_the_frame(browser, replay_page):
    """The canvas shows non-background pixels; moving the slider by keyboard shows another frame."""
    path, ep = replay_page
    browser.get(path.as_uri())
    assert browser.find_element(By.ID, "scene").get_attribute("data-frame") == "0"
    first = _canvas_image(browser)
    background = np.array([255, 255, 255])
    drawn = (np.abs(first - background).sum(axis=2) > 30).mean()
    assert drawn > 0.01, f"canvas looks blank: only {drawn:.2%} of its pixels differ from the background"
    # colours of the scene are there: the blue robot/path and the orange moving obstacles
    assert _has_colour(first, (31, 119, 180)), "no robot/path blue on the canvas"
    assert _has_colour(first, (255, 127, 14), tol=60), "no moving-obstacle orange on the canvas"

    slider = browser.find_element(By.ID, "slider")
    slider.click()
    slider.send_keys(Keys.END)
    assert slider.get_attribute("value") == str(ep.steps)
    assert browser.find_element(By.ID, "scene").get_attribute("data-frame") == str(ep.steps)
    last = _canvas_image(browser)
    changed = (np.abs(last - first).sum(axis=2) > 30).mean()
    assert changed > 0.002, f"moving the slider did not change the frame ({changed:.3%} of pixels changed)"
    status = browser.find_element(By.ID, "status").text
    assert status.startswith(f"step {ep.steps} / {ep.steps}")
    assert not _severe_logs(browser)


def test_replay_shows_metrics_and_plays(browser, replay_page):
    """The metrics table names the outcome; Play advances the frame; the speed control exists."""
    path, ep = replay_page
    browser.get(path.as_uri())
    table = browser.find_element(By.ID, "metrics").text
    assert ep.outcome in table and "path length" in table
    speed = browser.find_element(By.ID, "speed")
    speed.find_element(By.CSS_SELECTOR, "option[value='16']").click()
    browser.find_element(By.ID, "play").click()
    assert _wait_for_frame_past_zero(browser) > 0, "Play did not advance the replay"
    browser.find_element(By.ID, "play").click()  # pause
    assert browser.find_element(By.ID, "play").text == "Play"
    assert not _severe_logs(browser)


# issue 13's reproductions, each payload setting a window flag if it ever runs
INJECTIONS = {
    "placeholder": ("x __DATA__ $data $title", "<img src=x onerror=alert(window.__injected=1)>"),
    "comment": ("<!--<script>", "<!--<script>"),
    "script-end": ("</script><script>window.__injected=2</script>",
                   "</script><script>window.__injected=3;alert(3)</script><!--"),
    "line-separators": ("a\u2028b\u2029c", "d\u2028e\u2029f');window.__injected=4;('"),
}


def _no_alert(driver) -> bool:
    from selenium.common.exceptions import NoAlertPresentException

    try:
        driver.switch_to.alert
    except NoAlertPresentException:
        return True
    return False


def _wait_for_frame_past_zero(driver, seconds: float = 20.0) -> int:
    import time

    canvas = driver.find_element(By.ID, "scene")
    deadline = time.monotonic() + seconds
    while canvas.get_attribute("data-frame") == "0" and time.monotonic() < deadline:
        time.sleep(0.05)
    return int(canvas.get_attribute("data-frame"))


@pytest.mark.parametrize("case", sorted(INJECTIONS))
def test_hostile_scenario_text_runs_no_script_and_the_replay_still_plays(browser, replay_page, tmp_path, case):
    """A name or description made of markup shows as text: no injected script runs, the page plays."""
    path, ep = replay_page
    name, description = INJECTIONS[case]
    evil = load_scenario("paper-dynamic-obstacles").model_copy(update={"name": name, "description": description})
    ep = dataclasses.replace(ep, scenario=name)  # as if run in the renamed scenario (replays check the name)
    page = write_html_replay(ep, evil, tmp_path / "evil.html")
    browser.get(page.as_uri())
    assert browser.title == f"{name} · {ep.planner} · seed {ep.seed}"
    assert browser.execute_script("return document.getElementById('title').textContent") == browser.title
    subtitle = browser.execute_script("return document.getElementById('subtitle').textContent")
    assert subtitle.startswith(description + " — outcome: " + ep.outcome)
    assert browser.execute_script("return document.querySelectorAll('img').length") == 0
    assert browser.execute_script("return window.vulturenavReplay.frames") == ep.steps + 1
    browser.find_element(By.ID, "speed").find_element(By.CSS_SELECTOR, "option[value='16']").click()
    browser.find_element(By.ID, "play").click()
    assert _wait_for_frame_past_zero(browser) > 0, "Play did not advance the replay"
    assert _no_alert(browser), "an injected alert() ran"
    assert browser.execute_script("return typeof window.__injected") == "undefined"
    assert not _severe_logs(browser)


def test_the_injection_check_detects_a_naively_filled_page(browser, replay_page, tmp_path):
    """Control: the old fill (title replaced first, then the data, JSON as is) lets the payload run."""
    import html
    import json

    from vulturenav.viz.html import replay_data
    from vulturenav.viz.templates import REPLAY_TEMPLATE

    path, ep = replay_page
    name, description = INJECTIONS["placeholder"]
    evil = load_scenario("paper-dynamic-obstacles").model_copy(update={"name": name, "description": description})
    ep = dataclasses.replace(ep, scenario=name)
    naive = (REPLAY_TEMPLATE.template.replace("$title", html.escape(f"{name} · {ep.planner}"))
             .replace("$data", json.dumps(replay_data(ep, evil))))
    page = tmp_path / "naive.html"
    page.write_text(naive, encoding="utf-8")
    browser.get(page.as_uri())
    import time

    deadline = time.monotonic() + 10
    while _no_alert(browser) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _no_alert(browser), "the payload did not run on the naive page: the check above would prove nothing"
    browser.switch_to.alert.dismiss()
    assert browser.execute_script("return window.__injected") == 1
    assert any("Failed to load resource" in m for m in _severe_logs(browser))  # the live <img>; log drained


def _has_colour(img: np.ndarray, rgb, tol: int = 40) -> bool:
    return bool((np.abs(img - np.array(rgb)).sum(axis=2) < tol).any())


def test_report_page_shows_tables_and_figures(browser, tmp_path):
    """The report page renders its inline figure and its table, and a header click sorts the rows."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vulturenav.viz.html import write_html_report

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.bar(["avoa", "apso", "pso"], [30.4, 31.2, 33.0], color=["tab:blue", "tab:orange", "tab:green"])
    png = tmp_path / "bars_path_length.png"
    fig.savefig(png, dpi=80)
    plt.close(fig)
    rows = [{"planner": "pso", "path_length_mean": 33.0, "success_rate": 0.9},
            {"planner": "avoa", "path_length_mean": 30.4, "success_rate": 1.0},
            {"planner": "apso", "path_length_mean": 31.2, "success_rate": None}]
    page = write_html_report(tmp_path / "report.html", "Results of test.sqlite", intro="Three planners.",
                             tables=[("Summary", rows)], figures=[png])
    browser.get(page.as_uri())
    img = browser.find_element(By.CSS_SELECTOR, "figure img")
    assert browser.execute_script("return arguments[0].complete && arguments[0].naturalWidth", img) > 100
    shot = np.asarray(Image.open(io.BytesIO(img.screenshot_as_png)).convert("RGB")).astype(int)
    assert _has_colour(shot, (31, 119, 180)), "the inline figure was not drawn"
    table = browser.find_element(By.CSS_SELECTOR, "table.sortable")
    assert "n/a" in table.text
    header = table.find_elements(By.TAG_NAME, "th")[1]  # path_length_mean
    header.click()
    first = [r.find_elements(By.TAG_NAME, "td")[0].text for r in table.find_elements(By.CSS_SELECTOR, "tbody tr")]
    assert first == ["avoa", "apso", "pso"]
    header.click()
    first = [r.find_elements(By.TAG_NAME, "td")[0].text for r in table.find_elements(By.CSS_SELECTOR, "tbody tr")]
    assert first == ["pso", "apso", "avoa"]
    assert not _severe_logs(browser)


def test_vulturenav_report_html_in_the_browser(browser, tmp_path):
    """The real `vulturenav report` page of a tiny sweep shows its tables and every inline figure."""
    from vulturenav.bench.report import write_report
    from vulturenav.bench.runner import run_suite
    from vulturenav.bench.suite import make_suite

    db = tmp_path / "tiny.sqlite"
    run_suite(make_suite("tiny", ["paper-dynamic-obstacles"], ["straight", "apf"], 2, max_steps=60), db)
    files = write_report(db, tmp_path / "report", baseline="apf")
    page = next(f for f in files if f.name == "report.html")
    browser.get(page.as_uri())
    images = browser.find_elements(By.CSS_SELECTOR, "figure img")
    assert images, "the report has no inline figures"
    for img in images:
        assert browser.execute_script("return arguments[0].complete && arguments[0].naturalWidth", img) > 100
    tables = browser.find_elements(By.CSS_SELECTOR, "table.sortable")
    assert tables and "apf" in tables[0].text and "straight" in tables[0].text
    png = browser.get_screenshot_as_png()
    shot = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    assert (np.abs(shot - 255).sum(axis=2) > 30).mean() > 0.01
    assert not _severe_logs(browser)


def test_hostile_names_in_report_html_run_no_script(browser, tmp_path):
    """Scenario and planner names made of markup show as text in report.html; no injected script runs."""
    from vulturenav.bench.report import write_report
    from vulturenav.bench.runner import run_suite
    from vulturenav.bench.suite import make_suite
    from vulturenav.scenario import scenario_to_dict

    scen_name = "<img src=x onerror=window.__injected=1>"
    label = "</script><script>window.__injected=2</script>"
    spec = scenario_to_dict(load_scenario("paper-map2").model_copy(update={"name": scen_name}))
    db = tmp_path / "evil.sqlite"
    run_suite(make_suite("evil", [spec], ["straight", {"name": "apf", "label": label}], 1, max_steps=40), db)
    page = next(f for f in write_report(db, tmp_path / "report") if f.name == "report.html")
    assert page.parent == tmp_path / "report"
    browser.get(page.as_uri())
    text = browser.find_element(By.TAG_NAME, "body").text
    assert scen_name in text and label in text  # shown as text, not run
    assert _no_alert(browser), "an injected alert() ran"
    assert browser.execute_script("return typeof window.__injected") == "undefined"
    assert browser.execute_script("return document.querySelectorAll('img[src=\"x\"]').length") == 0
