"""The exported replay in a real browser: headless Chromium renders the leg and animates it.

Chromium's software WebGL (SwiftShader through ANGLE) draws the scene without a GPU. The browser
is driven through its DevTools protocol over a pipe (`tests/devtools.py`): a page is loaded, the
player is paused at a clip time and the frame is captured, so two clip times show two instants of
the animation, independent of the machine's speed. A page built from a hostile record (its
controller name, labels and config text, a page title and a scene name written to run script)
shows those strings as text and runs none of them. Without Chromium the tests are skipped, except
in CI (environment variable CI set), where they fail.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import time
from pathlib import Path

import h5py
import meshcat.geometry as mg
import numpy as np
import pytest
from devtools import BrowserError, Chromium

import hydftc.visualisation.replay
from hydftc import build_scenario, load_config, load_run, simulate
from hydftc.core.atomic import write_atomic
from hydftc.visualisation.replay import Shown, replay, replay_runs, replay_trace, static_visualizer
from hydftc.visualisation.replay_meshes import SKINS, mesh_directory

REPO = Path(__file__).resolve().parent.parent
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
EARLY, LATE = 0.3, 1.3  # clip times of the two frames compared [s]
CLIP = 2.0  # simulated duration of the replayed run [s]
PLAYING = 30.0  # [s] of wall time the player may take to show a clip time above 0 after opening
CHANGED = 30  # summed |RGB difference| above which a pixel counts as changed
LEG_PIXELS = 0.01  # fraction of changed pixels the leg must make against the empty scene
MOTION_PIXELS = 0.002  # fraction of pixels the motion must change between the two instants
MESH_PIXELS = 0.002  # fraction of pixels the HyQ meshes change against the scene without them


def _browser() -> str:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    message = f"no Chromium found (looked for {', '.join(BROWSERS)} on PATH)"
    if os.environ.get("CI", "").lower() not in ("", "0", "false"):
        pytest.fail(message + "; CI is set, so the browser test must run")
    pytest.skip(message)


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """One headless Chromium for the module's pages."""
    chromium = Chromium(_browser(), tmp_path_factory.mktemp("profile"))
    yield chromium
    chromium.close()


def frame(browser: Chromium, page: Path, clip_time: float) -> np.ndarray:
    """RGB pixels (H, W, 3) of `page` with its player paused at `clip_time` [s]."""
    try:
        browser.open(page)
        browser.evaluate(f"viewer.animator.pause(), viewer.animator.seek({clip_time})")
        return browser.screenshot()
    except BrowserError as error:
        pytest.fail(f"{page.name}: {error}")


def changed(a: np.ndarray, b: np.ndarray) -> float:
    """Fraction of pixels that differ between two screenshots."""
    return float(np.mean(np.abs(a - b).sum(axis=-1) > CHANGED))


def shown_time(browser: Chromium) -> float:
    """The clip time [s] the overlay shows."""
    text = browser.evaluate('document.getElementById("hydftc-time").textContent')
    shown = re.fullmatch(r"t = ([0-9.]+) s", text)
    assert shown, f"the overlay shows {text!r}, not a time"
    return float(shown.group(1))


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """A 2 s replay of the paper's figure scenario, the same scene without the leg, without
    its meshes, and without the overlay."""
    config = load_config(REPO / "configs" / "paper_fig.toml", {
        "simulation.duration": CLIP,
        "metrics.healthy_window": [0.5, 1.0],
        "metrics.faulty_window": [1.0, 2.0],
        "faults": [],
    })
    run = simulate(build_scenario(config), "proposed")
    workdir = tmp_path_factory.mktemp("browser")
    vis = replay_trace(run.trace, run.config, label="proposed")
    leg = write_atomic(workdir / "leg.html", vis.static_html())
    overlay, vis.window.overlay = vis.window.overlay, ""
    bare = write_atomic(workdir / "bare.html", vis.static_html())
    vis.window.overlay = overlay
    links = vis["hydftc"]["hyq_leg"]
    for skin in SKINS["hyq_leg"]:  # same scene, the meshes removed
        parent = links["base"] if skin.link == "hip_assembly" else links["joints"][
            {"upper_leg": "hip_fe", "lower_leg": "knee_fe"}[skin.link]]
        parent[f"mesh_{skin.link}"].delete()
    no_mesh = write_atomic(workdir / "no_mesh.html", vis.static_html())
    vis["hydftc"].delete()  # same camera and animation, nothing drawn
    empty = write_atomic(workdir / "empty.html", vis.static_html())
    return {"leg": leg, "bare": bare, "no_mesh": no_mesh, "empty": empty, "dir": workdir}


def test_the_leg_is_drawn_and_the_animation_advances(browser, pages):
    empty_shot = frame(browser, pages["empty"], LATE)
    early = frame(browser, pages["bare"], EARLY)
    late = frame(browser, pages["bare"], LATE)
    assert empty_shot.shape == (600, 800, 3)
    # WebGL rendered: meshcat's background gradient, not a blank page
    assert np.ptp(empty_shot.reshape(-1, 3), axis=0).max() > 50
    assert changed(late, empty_shot) > LEG_PIXELS, "the leg is not drawn"
    assert changed(early, late) > MOTION_PIXELS, "the animation does not advance"


def test_the_hyq_meshes_are_drawn(browser, pages):
    if mesh_directory() is None:
        pytest.skip("example-robot-data's HyQ meshes are not installed")
    with_meshes = frame(browser, pages["leg"], LATE)
    without = frame(browser, pages["no_mesh"], LATE)
    assert changed(with_meshes, without) > MESH_PIXELS, "the meshes are not drawn"


def test_the_player_plays_on_open(browser, pages):
    browser.open(pages["leg"])
    deadline = time.monotonic() + PLAYING
    while shown_time(browser) == 0.0 and time.monotonic() < deadline:
        browser.evaluate("new Promise((done) => setTimeout(done, 50))")
    first = shown_time(browser)
    assert first > 0.0, f"the overlay still shows t = 0 after {PLAYING:.0f} s"
    browser.evaluate("new Promise((done) => setTimeout(done, 300))")
    # On a loaded machine the first read can come after the clip's last frame (t = 1.97 s of
    # 2 s seen): it has then advanced from 0 to its end, and it stays there.
    at_end = first >= CLIP - 0.1
    assert at_end or shown_time(browser) != first, "the shown time does not advance"


def test_the_overlay_shows_fault_states_and_legend(browser, pages):
    browser.open(pages["leg"])
    page = browser.evaluate("document.documentElement.outerHTML")
    faults = re.search(r'id="hydftc-faults"[^>]*>(.*?)</div></div>', page, re.S).group(1)
    assert "proposed: hip_cylinder healthy, knee_cylinder healthy" in faults
    assert "P1 &minus; P2" in page or "P1 \u2212 P2" in page
    # meshcat's control panel and its Animations folder are open (play / pause visible)
    assert "Animations" in page and "close-button" in page and "Close Controls" in page
    # pixels: the overlay box is drawn over the scene's top-left corner
    with_box = frame(browser, pages["leg"], LATE)
    without = frame(browser, pages["bare"], LATE)
    corner = (slice(10, 60), slice(10, 200))
    assert changed(with_box[corner], without[corner]) > 0.3, "the overlay is not drawn"


# --------------------------------------------------------------------------- hostile strings
RUNS = "window.__ran = (window.__ran || []).concat"  # each payload adds its name when it runs
HOSTILE = (f"</script><script>document.title='PWNED';{RUNS}('script')</script>"
           f"<img src=x onerror=\"{RUNS}('markup')\"><!--<script>\u2028\u2029&amp;")
"""A controller name, a label and config text written to run script wherever a page inlines it."""
HOSTILE_TITLE = f"</title><img src=x onerror=\"{RUNS}('title')\">"
HOSTILE_NODE = f"<img src=x onerror=\"{RUNS}('scene')\">"  # no "/": one meshcat path element
SHORT_FAULT = {  # 0.5 s with a fault (a record holds at least one fault column)
    "simulation.duration": 0.5,
    "metrics.healthy_window": [0.1, 0.25],
    "metrics.faulty_window": [0.25, 0.5],
    "faults": [{"actuator": "hip_cylinder", "profile": "step", "onset": 0.25, "final": 1.0e-9}],
    "controller.detection_ignore_until": 0.05,
}
SHOWN = """[document.title, window.__ran || [], document.querySelectorAll("img").length,
 document.getElementById("hydftc-faults").textContent, document.body.textContent]"""


def _hostile_pages(record: Path, workdir: Path, prefix: str) -> dict[str, Path]:
    """The page `hydftc replay` writes for the record twice, and one with a hostile title and
    scene name."""
    twice = [load_run(record), load_run(record)]
    pages = {"record": replay(twice, html=workdir / f"{prefix}record.html", fps=10)}
    result = load_run(record)
    vis = replay_runs([Shown(result.controller, result.trace, result.config)],
                      static_visualizer(HOSTILE_TITLE), fps=10)
    vis["hydftc"][HOSTILE_NODE].set_object(mg.Sphere(0.01))
    pages["title"] = write_atomic(workdir / f"{prefix}title.html", vis.static_html())
    return {name: Path(page) for name, page in pages.items()}


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    """Pages of a record whose controller name and config text are `HOSTILE`: as exported, and
    as they would be without escaping (the control: there the payloads run)."""
    run = simulate(build_scenario(load_config(REPO / "configs" / "paper_fig.toml", SHORT_FAULT)),
                   "proposed")
    workdir = tmp_path_factory.mktemp("hostile")
    record = run.save(workdir / "run.h5")
    with h5py.File(record, "r+") as handle:  # what a record from someone else may hold
        handle.attrs["controller"] = HOSTILE
        config = json.loads(handle.attrs["config"])
        config["note"] = HOSTILE
        handle.attrs["config"] = json.dumps(config)
    escaped = _hostile_pages(record, workdir, "")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(hydftc.visualisation.replay, "script_json", json.dumps)
        patch.setattr(hydftc.visualisation.replay, "html_text", str)
        raw = _hostile_pages(record, workdir, "raw_")
    return {"escaped": escaped, "raw": raw}


def shown(browser: Chromium, page: Path) -> list:
    """Title, payloads run, <img> count, overlay text and body text of `page` once loaded."""
    try:
        browser.open(page)
        return browser.evaluate(SHOWN)
    except BrowserError as error:
        pytest.fail(f"{page.name}: {error}")


def test_a_hostile_record_runs_no_script_in_its_page(browser, hostile):
    title, ran, images, faults, text = shown(browser, hostile["escaped"]["record"])
    assert (title, ran, images) == ("hydftc replay: record", [], 0)
    # both runs' labels shown as text, the overlay's script working
    assert f"{HOSTILE} [1]: hip_cylinder " in faults  # healthy or leaking: the clip plays
    assert f"{HOSTILE} [2]: hip_cylinder " in faults
    title, ran, images, faults, text = shown(browser, hostile["escaped"]["title"])
    assert (title, ran, images) == (HOSTILE_TITLE, [], 0)
    assert f"{HOSTILE}: hip_cylinder " in faults
    assert HOSTILE_NODE in text  # meshcat's scene tree shows the node's name as text


def test_the_same_page_without_escaping_runs_the_payloads(browser, hostile):
    """The control: the hostile strings do run where a page inlines them raw."""
    title, ran, _, _, _ = shown(browser, hostile["raw"]["record"])
    assert title == "PWNED" and "script" in ran
    title, ran, _, _, _ = shown(browser, hostile["raw"]["title"])
    assert "title" in ran
    assert "scene" not in ran  # meshcat writes scene names as text in either case
