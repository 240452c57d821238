"""Calls of generated kernels by address: from Python, and with numba's JIT switched off."""

import os
import subprocess
import sys

import numpy as np
import pytest

from hydftc.compiler.pointers import call_from_python

DURATION = 0.004  # [s] of the paper scenario, run with and without the JIT

SCRIPT = """
import sys, numpy as np
from hydftc.simulation.config import load_config
from hydftc.simulation import build_scenario, run_closed_loop
duration = float(sys.argv[4])
config = load_config(sys.argv[1], {"simulation.duration": duration,
    "metrics.healthy_window": [0.0, duration / 2],
    "metrics.faulty_window": [duration / 2, duration]})
result = run_closed_loop(build_scenario(config), "proposed", sys.argv[3])
np.save(sys.argv[2], np.concatenate([result.trace.position, result.trace.pressure_cap], axis=1))
"""


def test_call_from_python_rejects_arrays_it_cannot_pass():
    with pytest.raises(TypeError, match="C-contiguous float64"):
        call_from_python(0, np.zeros(3, dtype=np.float32))
    with pytest.raises(TypeError, match="C-contiguous float64"):
        call_from_python(0, np.zeros((3, 3))[:, 0])


@pytest.mark.parametrize("backend", ["compiled", "python"])
def test_runs_with_the_jit_disabled_match_the_compiled_run(paper_config_path, tmp_path, backend):
    """NUMBA_DISABLE_JIT=1 (debugging): the kernels are called through ctypes instead."""
    runs = {}
    for jit in ("0", "1"):
        out = tmp_path / f"{backend}_{jit}.npy"
        env = dict(os.environ, NUMBA_DISABLE_JIT=jit)
        subprocess.run(
            [sys.executable, "-c", SCRIPT, str(paper_config_path), str(out), backend,
             str(DURATION)], env=env, check=True, timeout=600,
        )
        runs[jit] = np.load(out)
    scale = np.max(np.abs(runs["0"]), axis=0)
    np.testing.assert_allclose(runs["1"], runs["0"], rtol=0, atol=1e-9 * np.max(scale))
