"""Transient response after a fault onset: peak, integral of |e|, settling time (synthetic)."""

import math

import numpy as np
import pytest

from hydftc.analysis.transient import (
    SETTLING_FACTOR,
    joint_transients,
    settling_time,
    transient_responses,
)

PERIOD = 0.01  # [s]


def ramp_down(onset=1.0, end=4.0):
    """|e| = 1 deg until onset, a 3 deg step decaying linearly to 0 over 1 s, then 0.5 deg."""
    t = np.arange(0.0, end, PERIOD)  # (N,)
    e_deg = np.where(t < onset, 1.0, np.where(t < onset + 1.0, 3.0 * (1.0 - (t - onset)), 0.5))
    return t, np.radians(np.column_stack([e_deg, -e_deg]))  # (N, 2): sign must not matter


def test_settling_time_rules():
    t = np.arange(10) * PERIOD
    assert settling_time(t, np.zeros(10), 0.0, 1.0, PERIOD) == 0.0
    over = np.array([2.0, 2.0, 0.5, 2.0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5])
    assert settling_time(t, over, 0.0, 1.0, PERIOD) == pytest.approx(4 * PERIOD, abs=1e-12)
    assert settling_time(t, np.full(10, 2.0), 0.0, 1.0, PERIOD) is None


def test_joint_transients_closed_forms():
    t, e = ramp_down()
    out = joint_transients(t, e, onset=1.0, span=2.0, horizon=4.0, healthy_max=[1.0, 1.0])
    for jt in out:
        assert jt.peak == pytest.approx(3.0, abs=1e-9)
        assert jt.bound == SETTLING_FACTOR
        # integral over [1, 3): the ramp (3 deg * 1 s / 2) plus 1 s at 0.5 deg, rectangle rule
        assert jt.integral == pytest.approx(1.5 + 0.5, abs=0.02)
        # back within 1.5 deg when 3 (1 - s) <= 1.5: s = 0.5 s after the onset
        assert jt.settling_time == pytest.approx(0.5, abs=PERIOD + 1e-9)


def test_never_settles_and_empty_window():
    t, e = ramp_down()
    stuck = joint_transients(t, e, 1.0, 2.0, 4.0, healthy_max=[0.1, 0.1])
    assert all(jt.settling_time is None for jt in stuck)
    empty = joint_transients(t, e, 10.0, 2.0, 12.0, healthy_max=[1.0, 1.0])
    assert all(jt.peak is None and jt.integral is None for jt in empty)


def test_horizon_is_the_next_onset():
    t, e = ramp_down()
    out = transient_responses(t, e, (1.0, 1.2), ("a", "b"), 2.0, healthy_max=[1.0, 1.0])
    assert [r.actuator for r in out] == ["a", "b"]
    # "a": the search ends at b's onset, 0.2 s later, while |e| is still over the bound
    assert out[0].joints[0].settling_time is None
    assert out[1].joints[0].settling_time == pytest.approx(0.3, abs=PERIOD + 1e-9)
    d = out[1].to_dict()
    assert set(d) == {"onset", "joint1", "joint2"}
    assert set(d["joint1"]) == {"peak", "integral", "settling_time", "bound"}
    assert math.isclose(d["onset"], 1.2)


def test_healthy_actuator_has_no_entry():
    t, e = ramp_down()
    assert transient_responses(t, e, (None, 1.0), ("a", "b"), 2.0, [1.0, 1.0])[0].actuator == "b"
