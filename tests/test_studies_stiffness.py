"""The stiffest mode of the leg: estimates against eigenvalues, stability radii, measured limit."""

import math

import numpy as np
import pytest

from hydftc.simulation import build_scenario
from hydftc.simulation.config import load_config
from hydftc.studies.stiffness import (
    actuator_estimates,
    jacobian,
    perturbation_growth,
    stability_radius,
    stable_step,
    stiffest_mode,
)

COMMAND = np.array([0.5, -0.5])  # [V] held


@pytest.fixture(scope="module")
def scenario(paper_config_path):
    return build_scenario(load_config(paper_config_path))


def test_stability_radii_are_the_textbook_values():
    # Hairer and Wanner II, Fig. IV.2.1: RK4 2.785 on the negative real axis, 2 sqrt 2 on the
    # imaginary axis; third order (BS3) 2.513 on the real axis, sqrt 3 on the imaginary axis.
    assert stability_radius("rk4", math.pi) == pytest.approx(2.7853, abs=1e-4)
    assert stability_radius("rk4", math.pi / 2) == pytest.approx(2.0 * math.sqrt(2.0), abs=1e-4)
    assert stability_radius("bs3", math.pi) == pytest.approx(2.5127, abs=1e-4)
    assert stability_radius("bs3", math.pi / 2) == pytest.approx(math.sqrt(3.0), abs=1e-4)
    assert stable_step("rk4", complex(-1000.0, 0.0)) == pytest.approx(2.7853e-3, abs=1e-7)


def test_hydraulic_estimate_matches_the_linearised_plant(scenario):
    sc = scenario
    mode = stiffest_mode(sc.robot, sc.plant, 1.0, sc.initial_state, COMMAND)
    omega = max(e.natural_frequency for e in actuator_estimates(sc.robot, sc.plant,
                                                                sc.initial_state, COMMAND))
    print(f"stiffest eigenvalue {mode.eigenvalue:.4g}, estimated omega_h {omega:.4g} rad/s")
    # measured: |lambda| 528 1/s, knee omega_h 506 rad/s (the knee's hydraulic resonance)
    assert abs(mode.eigenvalue) == pytest.approx(omega, rel=0.1)
    assert mode.eigenvalue.real < 0.0  # damped
    values = np.linalg.eigvals(jacobian(sc.robot, sc.plant, 1.0, sc.initial_state, COMMAND))
    assert np.max(np.abs(values)) == pytest.approx(abs(mode.eigenvalue), rel=1e-12)


def test_rk4_stability_ends_where_predicted(scenario):
    """A perturbation along the stiffest mode decays below the predicted limit, grows above."""
    sc = scenario
    mode = stiffest_mode(sc.robot, sc.plant, 1.0, sc.initial_state, COMMAND)
    limit = stable_step("rk4", mode.eigenvalue)  # measured 5.59 ms
    below = perturbation_growth(sc.robot, sc.plant, mode, sc.initial_state, COMMAND, 0.9 * limit)
    above = perturbation_growth(sc.robot, sc.plant, mode, sc.initial_state, COMMAND,
                                1.05 * limit)
    print(f"RK4 limit {limit * 1e3:.3f} ms; growth per step at 0.9: {below:.3f}, 1.05: {above:.3f}")
    assert below < 1.0 < above
