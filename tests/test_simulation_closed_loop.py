"""The reference backend (Pinocchio plant, Python RK4) against the compiled closed loop."""

import numpy as np

from hydftc.config import load_config
from hydftc.simulation.runner import BACKENDS, simulate
from hydftc.simulation.setup import build_scenario

# [s] Pinocchio's Python path is slow (~1000 RK4 steps). Longer runs cannot agree to 1e-9:
# round-off differences between Pinocchio and the numba kernels (1e-16) are amplified by the
# closed loop (Levant's |sigma|^(2/3) is not Lipschitz at 0), measured on the position:
# 1e-14 at 0.05 s, 4e-13 at 0.1 s, 7e-12 at 0.2 s, 4e-10 at 0.3 s, 1.6e-6 at 0.5 s.
DURATION = 0.05
RTOL = 1e-9


def test_reference_and_compiled_trajectories_agree(paper_config_path):
    assert "reference" in BACKENDS
    config = load_config(paper_config_path, {
        "simulation.duration": DURATION, "metrics.healthy_window": [0.0, DURATION / 2],
        "metrics.faulty_window": [DURATION / 2, DURATION],
    })
    scenario = build_scenario(config)
    compiled = simulate(scenario, "proposed", backend="compiled")
    reference = simulate(scenario, "proposed", backend="reference")
    assert (compiled.backend, reference.backend) == ("compiled", "reference")
    for field in ("position", "velocity", "pressure_cap", "pressure_rod", "command"):
        a, b = getattr(compiled.trace, field), getattr(reference.trace, field)
        np.testing.assert_allclose(b, a, rtol=RTOL, atol=RTOL * np.max(np.abs(a)), err_msg=field)
    np.testing.assert_allclose(reference.trace.error, compiled.trace.error, rtol=RTOL, atol=1e-12)
