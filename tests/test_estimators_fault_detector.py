"""Fault detector (26): latching, start-up window, persistence and detection time."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.estimators.fault_detector import detector_state, detector_step, make_detector

T = 2e-4  # controller period [s]
RHO = 2e4  # threshold [N/s]


def run(params, t, x5):
    """Feed x5 (n, m); return the flags (n, m) after each sample and the final state."""
    state = detector_state(x5.shape[1])
    flags = np.empty_like(x5)
    for n, tn in enumerate(t):
        detector_step(params, state, x5[n], tn)
        flags[n] = state.flags
    return flags, state


def test_latches_after_a_short_excursion():
    t = np.arange(0.0, 1.0, T)
    x5 = np.zeros((t.size, 2))
    x5[(t >= 0.5) & (t < 0.5 + 3 * T), 0] = -1.5 * RHO  # three samples, negative sign
    flags, state = run(make_detector(RHO, T, channels=2), t, x5)
    assert np.all(flags[t < 0.5 - T / 2, 0] == 0.0)
    assert np.all(flags[t >= 0.5 - T / 2, 0] == 1.0)  # stays set after the excursion ends
    assert np.all(flags[:, 1] == 0.0)
    assert np.isnan(state.detection_time[1])


def test_threshold_is_inclusive_as_in_eq_26():
    _, state = run(make_detector(RHO, T), np.array([0.0]), np.array([[RHO]]))
    assert state.flags[0] == 1.0


def test_ignores_the_start_up_window():
    t = np.arange(0.0, 2.0, T)
    x5 = np.zeros((t.size, 1))
    x5[t < 1.0, 0] = 5 * RHO  # observer transient
    x5[(t > 1.5) & (t < 1.6), 0] = 5 * RHO  # a real fault
    _, state = run(make_detector(RHO, T, ignore_until=1.2), t, x5)
    assert state.flags[0] == 1.0
    assert 1.5 <= state.detection_time[0] <= 1.5 + T


def test_respects_hold_time():
    hold = 0.01
    t = np.arange(0.0, 1.0, T)
    x5 = np.zeros((t.size, 2))
    x5[(t >= 0.2) & (t < 0.2 + 0.5 * hold), 0] = 2 * RHO  # too short: no detection
    x5[(t >= 0.3) & (t < 0.3 + 0.5 * hold), 1] = 2 * RHO  # too short, then
    x5[t >= 0.5, 1] = 2 * RHO  # persistent
    _, state = run(make_detector(RHO, T, hold_time=hold, channels=2), t, x5)
    assert state.flags[0] == 0.0
    assert state.flags[1] == 1.0
    assert 0.5 + hold - T <= state.detection_time[1] <= 0.5 + hold + T


def test_detection_time_within_one_period_of_crossing():
    rng = np.random.default_rng(42)
    t = np.arange(0.0, 3.0, T)
    t_cross = rng.uniform(1.0, 2.0, size=3)
    # ramps crossing rho at t_cross
    x5 = RHO * np.maximum(0.0, 1.0 + 10.0 * (t[:, None] - t_cross[None, :]))
    _, state = run(make_detector([RHO] * 3, T), t, x5)
    assert np.all(state.detection_time >= t_cross)
    assert np.all(state.detection_time <= t_cross + T)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"threshold": 0.0, "period": T}, r"threshold\[0\] = 0.0 \[N/s\]"),
        ({"threshold": [1.0, -1.0], "period": T}, r"threshold\[1\] = -1.0"),
        ({"threshold": [[1.0]], "period": T}, "1-D array"),
        ({"threshold": 1.0, "period": 0.0}, r"period = 0.0 \[s\]"),
        ({"threshold": 1.0, "period": T, "ignore_until": -1.0}, "ignore_until = -1.0"),
        ({"threshold": 1.0, "period": T, "hold_time": float("inf")}, "hold_time = inf"),
    ],
)
def test_factory_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        make_detector(**kwargs)


def test_state_factory_error():
    with pytest.raises(ConfigError, match="m = 0 channels"):
        detector_state(0)


def test_channel_mismatch_is_caught_in_the_kernel():
    params = make_detector(RHO, T)  # one channel
    with pytest.raises(ConfigError, match="channel count"):
        detector_step(params, detector_state(2), np.zeros(2), 0.0)
    with pytest.raises(ConfigError, match="channels = 0"):
        make_detector(RHO, T, channels=0)
