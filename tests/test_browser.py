"""The exported replay in a real browser: headless Chromium renders the leg and animates it.

Chromium's software WebGL (SwiftShader through ANGLE) draws the scene without a GPU. Screenshots
are taken with the command line (``--screenshot``) after a virtual-time budget, so that two
budgets show two instants of the animation. Without Chromium the test is skipped, except in CI
(environment variable CI set), where it fails.
"""

from __future__ import annotations

import os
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

REPO = Path(__file__).resolve().parent.parent
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",  # software WebGL
    "--hide-scrollbars", "--window-size=800,600",
]
EARLY, LATE = 300, 1300  # virtual-time budgets [ms]
TIMEOUT = 120  # [s] per screenshot
CHANGED = 30  # summed |RGB difference| above which a pixel counts as changed
LEG_PIXELS = 0.01  # fraction of changed pixels the leg must make against the empty scene
MOTION_PIXELS = 0.002  # fraction of pixels the motion must change between the two instants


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
    profile = workdir / f"profile_{page.stem}_{budget_ms}"
    args = [browser, *FLAGS, f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}",
            f"--screenshot={out}", page.as_uri()]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        log, _ = proc.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the browser and its helpers: our own group
        proc.communicate()
        pytest.fail(f"{browser} did not finish a screenshot of {page.name} in {TIMEOUT} s")
    if proc.returncode != 0 or not out.exists():
        tail = log.decode(errors="replace")[-2000:]
        pytest.fail(f"{browser} exited with {proc.returncode} without {out.name}:\n{tail}")
    return np.asarray(Image.open(out).convert("RGB"), dtype=int)


def changed(a: np.ndarray, b: np.ndarray) -> float:
    """Fraction of pixels that differ between two screenshots."""
    return float(np.mean(np.abs(a - b).sum(axis=-1) > CHANGED))


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """A 2 s replay of the paper's figure scenario and the same scene without the leg."""
    config = load_config(REPO / "configs" / "paper_fig.toml", {
        "simulation.duration": 2.0,
        "metrics.healthy_window": [0.5, 1.0],
        "metrics.faulty_window": [1.0, 2.0],
        "faults": [],
    })
    run = simulate(build_scenario(config), "proposed")
    workdir = tmp_path_factory.mktemp("browser")
    vis = replay_trace(run.trace, run.config)
    leg = write_atomic(workdir / "leg.html", vis.static_html())
    vis["hydftc"].delete()  # same camera and animation, nothing drawn
    empty = write_atomic(workdir / "empty.html", vis.static_html())
    return leg, empty, workdir


def test_the_leg_is_drawn_and_the_animation_advances(pages):
    browser = _browser()
    leg, empty, workdir = pages
    empty_shot = screenshot(browser, empty, LATE, workdir)
    early = screenshot(browser, leg, EARLY, workdir)
    late = screenshot(browser, leg, LATE, workdir)
    assert empty_shot.shape == (600, 800, 3)
    # WebGL rendered: meshcat's background gradient, not a blank page
    assert np.ptp(empty_shot.reshape(-1, 3), axis=0).max() > 50
    assert changed(late, empty_shot) > LEG_PIXELS, "the leg is not drawn"
    assert changed(early, late) > MOTION_PIXELS, "the animation does not advance"
