"""The online form of residual_bank (hydftc.diagnosers.online_bank) against closed forms."""

import math

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from hydftc.analysis.diagnosis import measurements_of
from hydftc.diagnosers.alarms import decode_alarms
from hydftc.diagnosers.online_bank import (
    BULK,
    BULK_HIGH,
    BULK_LOW,
    FIRST,
    GAIN,
    RESIDUAL,
    SLOTS,
    filter_matrices,
    fit,
    noise_gains,
    online_bank,
)
from hydftc.diagnosers.registry import registry
from hydftc.diagnosers.state_variable_filter import derivatives, make_filter
from hydftc.plant import compile_plant
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario

W, T = 2.0 * math.pi * 25.0, 2.0e-3  # the defaults: 25 Hz, rows at 500 Hz


def _run_chain(y):
    ad, bd, outputs = filter_matrices(W, T)
    x = np.full(3, y[0])  # at rest on the first sample, as `advance` starts it
    out = []
    for value in y:
        out.append(outputs @ x)
        x = ad @ x + bd * value
    return np.array(out)


def test_the_chain_is_the_offline_state_variable_filter():
    y = np.random.default_rng(0).normal(size=400).cumsum()
    chain = _run_chain(y)
    offline = derivatives(make_filter(W, 3, T), y, 3)
    for k in range(3):  # both exact for a held input: equal to round-off
        np.testing.assert_allclose(chain[:, k], offline[k], rtol=0.0,
                                   atol=1e-12 * np.abs(offline[k]).max())


def test_a_ramp_comes_out_delayed_by_three_time_constants_with_its_slope():
    t = np.arange(2000) * T
    chain = _run_chain(3.0 * t)
    late = t > 1.0  # transients of exp(-w t) gone
    # a held ramp is a staircase: its mean lags the ramp by T / 2, and the sampled slope of
    # its filtered form is off by a fraction of order (w T)^3 / 4! (4e-5 measured)
    np.testing.assert_allclose(chain[late, 1], 3.0, rtol=2 * (W * T) ** 3 / 24)
    np.testing.assert_allclose(chain[late, 0], 3.0 * (t[late] - T / 2 - 3.0 / W),
                               atol=3.0 * T * 0.1)


def test_the_noise_gains_are_the_impulse_responses_energy():
    ad, bd, outputs = filter_matrices(W, T)
    gains = noise_gains(ad, bd, outputs)
    noise = np.random.default_rng(1).normal(size=200_000)
    measured = _run_chain(noise)[1000:].std(axis=0)
    np.testing.assert_allclose(measured, gains, rtol=0.02)


@pytest.fixture(scope="module")
def bank(leg, paper_config_path):
    scenario = build_scenario(load_config(paper_config_path), leg)
    params = registry.make("residual_bank", leg).params
    return online_bank(leg, compile_plant(scenario.model), 2.0e-4, params)


@pytest.mark.parametrize("seed", range(5))
def test_the_bounded_fit_is_the_bounded_least_squares(bank, seed):
    rng = np.random.default_rng(seed)
    rows = rng.normal(size=(300, SLOTS))
    rows[:, RESIDUAL] = rows[:, FIRST] * 2.0 + rows[:, FIRST + GAIN] * 0.4 + rng.normal(
        size=300) * 0.3  # a fault, a gain error beyond the tolerance, noise
    bank.state.gram[:] = 0.0
    bank.state.gram[0] = rows.T @ rows
    bank.state.leftover[:] = 0.0
    left, theta = fit(bank.params, bank.state, 0, -1, FIRST)
    a = rows[:, [FIRST, FIRST + GAIN, BULK]]
    p = bank.params
    exact = lsq_linear(a, rows[:, RESIDUAL], bounds=(
        [p.lower[FIRST], -p.gain_tolerance, BULK_LOW], [p.upper[FIRST], p.gain_tolerance,
                                                        BULK_HIGH]))
    assert left == pytest.approx(2.0 * exact.cost, rel=1e-4)
    assert theta == pytest.approx(exact.x[0], rel=1e-3)
    assert bank.state.nu[0, 0] == pytest.approx(0.15)  # the gain nuisance at its bound


LOOP = {"simulation.duration": 1.2, "simulation.record_period": 1.0e-3,
        "metrics.healthy_window": [0.0, 0.6], "metrics.faulty_window": [0.6, 1.2],
        "disturbances.matched.amplitudes": [0.0, 0.0], "noise.position_std": 1.0e-4,
        "noise.pressure_std": 2.0e4, "diagnosis.diagnoser": "residual_bank"}
STUCK = {"type": "pressure_sensor", "actuator": "knee_cylinder", "chamber": "cap",
         "mode": "stuck", "profile": "step", "onset": 0.8}


@pytest.mark.parametrize("faults", [[], [STUCK]], ids=["healthy", "stuck"])
def test_in_the_loop_it_stays_silent_when_healthy_and_names_a_stuck_sensor(
        leg, paper_config_path, faults):
    config = load_config(paper_config_path, {**LOOP, "faults": faults})
    out = run_closed_loop(build_scenario(config, leg), "bc2")
    alarms = decode_alarms(leg, out.trace.alarm)
    if not faults:
        assert alarms == ()  # decisions from 0.6 s on: six of them, with the stated noise
        return
    assert [(a.fault_type, a.location, a.mode) for a in alarms] == [
        ("pressure_sensor", "knee_cylinder cap", "stuck")]
    assert 0.8 < alarms[0].time <= 0.8 + 0.021  # 0.02 s of equal samples


KNEE_LEAK = {"type": "external_leakage", "actuator": "knee_cylinder", "chamber": "cap",
             "onset": 2.0, "magnitude": 1.5e-9}


@pytest.mark.slow
def test_online_and_offline_name_the_same_fault_on_a_catalogue_case(leg, paper_config_path):
    """A knee external leak of the catalogue (docs/diagnosis.md, online against offline)."""
    config = load_config(paper_config_path, {
        **LOOP, "simulation.duration": 7.0, "simulation.record_period": 2.0e-4,
        "metrics.healthy_window": [0.5, 2.0], "metrics.faulty_window": [2.0, 7.0],
        "simulation.on_limit": "continue", "faults": [KNEE_LEAK]})
    out = run_closed_loop(build_scenario(config, leg), "bc2")
    online = decode_alarms(leg, out.trace.alarm)
    offline = registry.make("residual_bank", leg, load_force=[10.0, 0.0, -20.0],
                            load_rate=1.0).diagnose(measurements_of(out.trace))
    named = {(a.fault_type, a.location) for a in online if a.isolated}
    assert named == {("external_leakage", "knee_cylinder cap")}  # no other type, ever
    assert (online[-1].fault_type, online[-1].location) == (
        offline[-1].fault_type, offline[-1].location)
    assert online[-1].magnitude == pytest.approx(out.trace.fault_value[
        np.searchsorted(out.trace.time, online[-1].time), 0], rel=0.5)
