"""Structured residuals from measurements and the declared model (hydftc.diagnosers.residuals)."""

import numpy as np
import pytest
from diagnosis_runs import LOAD, ONSET, leak, short_run

from hydftc.analysis.diagnosis import measurements_of
from hydftc.diagnosers.residuals import (
    chamber_faults,
    filter_signals,
    kinematics,
    residual_model,
    residuals,
)
from hydftc.diagnosers.state_variable_filter import make_filter, sample_period

#: A healthy noise-free run's residuals, relative to the valve flows and the hydraulic torques:
#: what the filter's approximation (filtered products for products of filtered signals) leaves.
HEALTHY_FLOW_SHARE = 2e-3
HEALTHY_TORQUE = 0.3  # [N m]


def _residuals(leg, result, rows_every=10):
    meas = measurements_of(result.trace)
    model = residual_model(leg, load_force=np.array(LOAD["load_force"]),
                           load_rate=LOAD["load_rate"])
    filt = make_filter(2 * np.pi * 25.0, 3, sample_period(meas.time))
    rows = np.arange(0, meas.time.size, rows_every)
    sig = filter_signals(model, filt, meas, rows)
    return residuals(model, meas.time, sig, kinematics(leg, sig.q, sig.qd)), sig


def test_healthy_noise_free_residuals_are_near_zero(leg):
    res, sig = _residuals(leg, short_run())
    late = res.time > 0.1  # the filter's start
    flow = np.sqrt(np.mean(sig.flow1[late] ** 2, axis=0))  # (n_v,) ~1e-5 m^3/s
    for r in (res.r_a, res.r_b):
        assert (np.sqrt(np.mean(r[late] ** 2, axis=0)) < HEALTHY_FLOW_SHARE * flow).all()
    assert np.abs(res.r_f[late]).max() < HEALTHY_TORQUE
    assert res.r_p is None


def test_an_internal_leak_moves_r_a_and_r_b_in_opposite_directions(leg):
    res, _ = _residuals(leg, short_run(leak()))
    after = res.time > ONSET + 0.05
    r_a, r_b = res.r_a[after, 1], res.r_b[after, 1]  # knee
    before = (res.time > 0.1) & (res.time < ONSET)
    assert np.sqrt(np.mean(r_a**2)) > 30 * np.sqrt(np.mean(res.r_a[before, 1] ** 2))
    np.testing.assert_allclose(r_a, -r_b, atol=0.03 * np.abs(r_a).max())
    assert np.corrcoef(r_a, r_b)[0, 1] < -0.999
    assert np.abs(res.r_a[after, 0]).max() < 0.05 * np.abs(r_a).max()  # the hip stays healthy


def test_chamber_faults_follow_the_plants_signs(leg):
    meas = measurements_of(short_run().trace)
    model = residual_model(leg)
    d_a, d_b = chamber_faults(model, meas, internal=np.array([0.0, 1e-9]))
    np.testing.assert_allclose(d_a, -d_b)
    assert (np.sign(d_a[:, 1]) == np.sign(meas.p1[:, 1] - meas.p2[:, 1])).all()
    d_a, d_b = chamber_faults(model, meas, external_cap=np.array([1e-9, 0.0]))
    ret = model.actuators.return_pressure[0]
    assert (np.sign(d_a[:, 0]) == np.sign(meas.p1[:, 0] - ret)).all() and not d_b.any()
    d_a, d_b = chamber_faults(model, meas, gain_factor=np.array([1.0, 0.0]))
    q1 = meas.u[:, 1] * model.actuators.valve_gain[1]  # the sign of the valve flow is u's
    assert (np.sign(d_a[:, 1]) == np.sign(q1)).all()


@pytest.mark.parametrize("step", [1, 10])
def test_rows_pick_samples_of_the_same_filtered_signals(leg, step):
    res, _ = _residuals(leg, short_run(), rows_every=step)
    assert res.r_a.shape[0] == int(np.ceil(short_run().trace.time.size / step))
