"""Valve dynamics: the second-order spool's response and the deadband."""

import numpy as np
import pytest

from hydftc.actuators.valve import (
    ValveDynamics,
    deadband_command,
    ideal_valves,
    spool_acceleration,
    state_size,
)


@pytest.mark.parametrize(
    ("u", "expected"), [(2.0, 1.5), (-2.0, -1.5), (0.4, 0.0), (-0.5, 0.0), (0.5, 0.0)]
)
def test_deadband_removes_its_half_width(u: float, expected: float) -> None:
    assert deadband_command(u, 0.5) == expected


def _spool_response(frequency: float, damping: float, omega: float, periods: int) -> np.ndarray:
    """x_s(t) (N,) [V] of the spool driven by u = sin(omega t), by RK4 from rest."""
    h = 2.0 * np.pi / omega / 400.0  # 400 steps per input period [s]

    def rates(t: float, s: np.ndarray) -> np.ndarray:
        return np.array([s[1], spool_acceleration(np.sin(omega * t), s[0], s[1], frequency,
                                                  damping)])  # fmt: skip

    s, t, out = np.zeros(2), 0.0, []
    for _ in range(400 * periods):
        k1 = rates(t, s)
        k2 = rates(t + h / 2, s + h / 2 * k1)
        k3 = rates(t + h / 2, s + h / 2 * k2)
        k4 = rates(t + h, s + h * k3)
        s, t = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
        out.append(s[0])
    return np.array(out)


@pytest.mark.parametrize("damping", [0.5, 0.7])
def test_spool_at_its_natural_frequency_lags_90_degrees_with_gain_one_over_two_zeta(
    damping: float,
) -> None:
    """|G(j w_n)| = 1 / (2 zeta), phase -90 deg: x_s = -cos(w_n t) / (2 zeta) in steady state."""
    frequency = 1600.0  # [rad/s]
    x = _spool_response(frequency, damping, frequency, periods=30)[-400:]  # last period
    t = 2.0 * np.pi / frequency / 400.0 * np.arange(400 * 29 + 1, 400 * 30 + 1)
    np.testing.assert_allclose(x, -np.cos(frequency * t) / (2 * damping), atol=2e-3)


def test_spool_follows_slow_commands() -> None:
    """Far below w_n the spool is the ideal valve: |G| = 1 within (omega / w_n)^2."""
    x = _spool_response(1600.0, 0.5, 16.0, periods=3)[-400:]
    assert np.max(np.abs(x)) == pytest.approx(1.0, abs=2e-4)


def test_state_size_counts_the_spool_states() -> None:
    assert state_size(ideal_valves(3)) == 12
    valves = ideal_valves(3)._replace(second_order=True)
    assert isinstance(valves, ValveDynamics) and state_size(valves) == 18
