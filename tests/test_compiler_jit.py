"""The compiler layer's plumbing: the package-stamped cache key, and NUMBA_DISABLE_JIT=1."""

import os
import posixpath
import subprocess
import sys

import numpy as np

from hydftc.compiler import locator
from hydftc.plant import dynamics
from hydftc.simulation import build_scenario
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop

DURATION = 0.004  # [s] 20 controller samples: the plain-Python loop takes about a second
OVERRIDES = {"simulation.duration": DURATION, "metrics.healthy_window": [0.0, DURATION / 2],
             "metrics.faulty_window": [DURATION / 2, DURATION]}


def test_hydftc_functions_are_keyed_on_the_whole_package():
    assert locator.PackageCacheImpl._locator_classes[0] is locator.PackageStampedLocator
    assert isinstance(dynamics.plant_derivative._cache, locator.PackageCache)
    assert isinstance(dynamics.plant_derivative._cache._impl.locator, locator.PackageStampedLocator)
    other = posixpath.join  # a function of another package's file: numba's own locators
    assert locator.PackageStampedLocator.from_function(other, other.__code__.co_filename) is None

    ours = dynamics.plant_derivative.py_func
    stamped = locator.PackageStampedLocator.from_function(ours, ours.__code__.co_filename)
    assert stamped.get_source_stamp()[1] == locator.package_digest()
    assert len(locator.package_digest()) == 64


def test_a_run_with_numba_disabled_matches_the_compiled_run(paper_config_path, tmp_path):
    """NUMBA_DISABLE_JIT=1 (debugging): every kernel as plain Python, the same trajectory."""
    script = (
        "import sys, numpy as np\n"
        "from hydftc.simulation.config import load_config\n"
        "from hydftc.simulation import build_scenario\n"
        "from hydftc.simulation.runner import run_closed_loop\n"
        f"config = load_config(sys.argv[1], {OVERRIDES!r})\n"
        "out = run_closed_loop(build_scenario(config), 'proposed')\n"
        "np.save(sys.argv[2], np.concatenate([out.trace.position.ravel(), out.trace.command"
        ".ravel()]))\n"
    )
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    subprocess.run([sys.executable, "-c", script, str(paper_config_path),
                    str(tmp_path / "python.npy")], check=True, timeout=600, env=env)
    out = run_closed_loop(build_scenario(load_config(paper_config_path, OVERRIDES)), "proposed")
    compiled = np.concatenate([out.trace.position.ravel(), out.trace.command.ravel()])
    python = np.load(tmp_path / "python.npy")
    assert python.shape == compiled.shape and np.all(np.isfinite(python))
    np.testing.assert_allclose(python, compiled, rtol=1e-12, atol=0.0)
