"""The exported replay in a real browser: headless Chromium renders the leg and animates it.

Chromium's software WebGL (SwiftShader through ANGLE) draws the scene without a GPU. Screenshots
are taken with the command line (``--screenshot``) after a virtual-time budget, so that two
budgets show two instants of the animation. Without Chromium the test is skipped, except in CI
(environment variable CI set), where it fails.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from hydftc import build_scenario, load_config, simulate
from hydftc.atomic import write_atomic
from hydftc.replay import replay_trace
from hydftc.replay_meshes import SKINS, mesh_directory

REPO = Path(__file__).resolve().parent.parent
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",  # software WebGL
    "--hide-scrollbars", "--window-size=800,600",
]
EARLY, LATE = 300, 1300  # virtual-time budgets [ms]
TIMEOUT = 300  # [s] per screenshot attempt: a hang guard (software WebGL beside a busy worker)
ATTEMPTS = 2  # headless Chromium with a virtual-time budget once hung for 600 s under load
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


def screenshot(browser: str, page: Path, budget_ms: int, workdir: Path) -> np.ndarray:
    """RGB pixels (H, W, 3) of `page` after `budget_ms` of virtual time."""
    out = workdir / f"{page.stem}_{budget_ms}.png"
    for attempt in range(ATTEMPTS):  # a fresh profile each: a killed browser may leave a lock
        profile = workdir / f"profile_{page.stem}_{budget_ms}_{attempt}"
        args = [browser, *FLAGS, f"--user-data-dir={profile}",
                f"--virtual-time-budget={budget_ms}", f"--screenshot={out}", page.as_uri()]
        proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            log, _ = proc.communicate(timeout=TIMEOUT)
            break
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # the browser and its helpers: our own group
            proc.communicate()
    else:
        pytest.fail(f"{browser} did not finish a screenshot of {page.name} in {ATTEMPTS} "
                    f"attempts of {TIMEOUT} s")
    if proc.returncode != 0 or not out.exists():
        tail = log.decode(errors="replace")[-2000:]
        pytest.fail(f"{browser} exited with {proc.returncode} without {out.name}:\n{tail}")
    return np.asarray(Image.open(out).convert("RGB"), dtype=int)


def changed(a: np.ndarray, b: np.ndarray) -> float:
    """Fraction of pixels that differ between two screenshots."""
    return float(np.mean(np.abs(a - b).sum(axis=-1) > CHANGED))


def dom(browser: str, page: Path, budget_ms: int, workdir: Path) -> str:
    """The page's DOM after `budget_ms` of virtual time (scripts run)."""
    profile = workdir / f"profile_dom_{page.stem}_{budget_ms}"
    args = [browser, *FLAGS, f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}",
            "--dump-dom", page.as_uri()]
    done = subprocess.run(args, capture_output=True, timeout=TIMEOUT, start_new_session=True)
    if done.returncode != 0:
        pytest.fail(f"{browser} --dump-dom exited with {done.returncode}")
    return done.stdout.decode(errors="replace")


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """A 2 s replay of the paper's figure scenario, the same scene without the leg, without
    its meshes, and without the overlay."""
    config = load_config(REPO / "configs" / "paper_fig.toml", {
        "simulation.duration": 2.0,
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


def test_the_leg_is_drawn_and_the_animation_advances(pages):
    browser = _browser()
    workdir = pages["dir"]
    empty_shot = screenshot(browser, pages["empty"], LATE, workdir)
    early = screenshot(browser, pages["bare"], EARLY, workdir)
    late = screenshot(browser, pages["bare"], LATE, workdir)
    assert empty_shot.shape == (600, 800, 3)
    # WebGL rendered: meshcat's background gradient, not a blank page
    assert np.ptp(empty_shot.reshape(-1, 3), axis=0).max() > 50
    assert changed(late, empty_shot) > LEG_PIXELS, "the leg is not drawn"
    assert changed(early, late) > MOTION_PIXELS, "the animation does not advance"


def test_the_hyq_meshes_are_drawn(pages):
    if mesh_directory() is None:
        pytest.skip("example-robot-data's HyQ meshes are not installed")
    browser = _browser()
    with_meshes = screenshot(browser, pages["leg"], LATE, pages["dir"])
    without = screenshot(browser, pages["no_mesh"], LATE, pages["dir"])
    assert changed(with_meshes, without) > MESH_PIXELS, "the meshes are not drawn"


def test_the_overlay_shows_time_fault_states_and_legend(pages):
    browser = _browser()
    page = dom(browser, pages["leg"], LATE, pages["dir"])
    time = re.search(r'id="hydftc-time"[^>]*>t = ([0-9.]+) s<', page)
    assert time, "no time on screen"
    assert float(time.group(1)) > 0.0, "the player does not play on open"
    faults = re.search(r'id="hydftc-faults"[^>]*>(.*?)</div></div>', page, re.S).group(1)
    assert "proposed: hip_cylinder healthy, knee_cylinder healthy" in faults
    assert "P1 &minus; P2" in page or "P1 \u2212 P2" in page
    # meshcat's control panel and its Animations folder are open (play / pause visible)
    assert "Animations" in page and "close-button" in page and "Close Controls" in page
    # pixels: the overlay box is drawn over the scene's top-left corner
    with_box = screenshot(browser, pages["leg"], LATE, pages["dir"])
    without = screenshot(browser, pages["bare"], LATE, pages["dir"])
    corner = (slice(10, 60), slice(10, 200))
    assert changed(with_box[corner], without[corner]) > 0.3, "the overlay is not drawn"
