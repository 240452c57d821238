"""The isolating diagnoser end to end on short runs (hydftc.diagnosers.residual_bank)."""

import math

import numpy as np
import pytest
from diagnosis_runs import ONSET, SHORT_BANK, leak, short_run

from hydftc.analysis.diagnosis import measurements_of
from hydftc.core.errors import ConfigError
from hydftc.diagnosers import registry


def test_a_healthy_run_with_the_stated_noise_raises_no_alarm(leg):
    bank = registry.make("residual_bank", leg, **SHORT_BANK)
    assert bank.diagnose(measurements_of(short_run(noise=True).trace)) == ()


def test_an_internal_leak_is_isolated_and_sized(leg):
    bank = registry.make("residual_bank", leg, **SHORT_BANK)
    alarms = bank.diagnose(measurements_of(short_run(leak(), noise=True).trace))
    isolated = [a for a in alarms if a.isolated]
    assert isolated, alarms
    first = isolated[0]
    assert (first.fault_type, first.location) == ("internal_leakage", "knee_cylinder")
    assert ONSET < first.time < ONSET + 0.4
    assert first.magnitude == pytest.approx(1.5e-9, rel=0.1)
    assert first.explained >= 0.9 and first.runner_up != ""
    assert all(a.time >= ONSET for a in alarms)  # nothing before the fault


def test_a_stuck_pressure_sensor_is_caught_by_its_signal(leg):
    fault = (("type", "pressure_sensor"), ("actuator", "hip_cylinder"), ("chamber", "rod"),
             ("mode", "stuck"), ("profile", "step"), ("onset", ONSET))
    bank = registry.make("residual_bank", leg, **SHORT_BANK)
    alarms = bank.diagnose(measurements_of(short_run(fault, noise=True).trace))
    assert [(a.fault_type, a.location, a.mode) for a in alarms][:1] == [
        ("pressure_sensor", "hip_cylinder rod", "stuck")]
    assert math.isnan(alarms[0].magnitude)


def test_the_analysis_exposes_residuals_noise_and_channels(leg):
    bank = registry.make("residual_bank", leg, **SHORT_BANK)
    analysis = bank.analyse(measurements_of(short_run(noise=True).trace))
    names = analysis.pipeline.channel_names()
    assert names == ["r_A hip_cylinder", "r_A knee_cylinder", "r_B hip_cylinder",
                     "r_B knee_cylinder", "r_F hip_fe", "r_F knee_fe"]
    assert analysis.noise.shape == analysis.pipeline.stacked(analysis.pipeline.base).shape
    assert (np.sqrt(np.mean(analysis.noise**2, axis=0)) > 0).all()
    without = registry.make("residual_bank", leg, **{**SHORT_BANK, "force_balance": False})
    assert len(without.analyse(measurements_of(short_run().trace)).pipeline.channel_names()) == 4


def test_parameters_are_validated(leg):
    with pytest.raises(ConfigError, match=r"residual_bank: unknown parameter 'windw'.*did you "
                       r"mean 'window'\?"):
        registry.make("residual_bank", leg, windw=1.0)
    with pytest.raises(ConfigError, match=r"residual_bank\.explained_min = 1\.5 - is out of"):
        registry.make("residual_bank", leg, explained_min=1.5)


@pytest.fixture(scope="module")
def sensed_leg():
    from short_scenarios import SENSED_LEG

    from hydftc.model import load_robot

    return load_robot(SENSED_LEG)


@pytest.mark.parametrize(("fault", "expected"), [
    ((("type", "supply_sensor"), ("actuator", "knee_cylinder"), ("mode", "bias"),
      ("profile", "step"), ("onset", ONSET), ("magnitude", 1.0e6)),
     ("supply_sensor", "knee_cylinder", "bias", 1.0e6)),
    ((("type", "supply_sensor"), ("actuator", "hip_cylinder"), ("mode", "stuck"),
      ("profile", "step"), ("onset", ONSET)), ("supply_sensor", "hip_cylinder", "stuck", None)),
    ((("type", "supply_pressure_drop"), ("supply", "main"), ("profile", "step"),
      ("onset", ONSET), ("magnitude", 2.0e6)), ("supply_pressure_drop", "supply main", "", 2e6)),
])
def test_a_supply_sensor_tells_its_own_faults_from_a_supply_drop(sensed_leg, fault, expected):
    """With the supply read at both ports, its faults and a real drop have their own names."""
    from short_scenarios import SENSED_LEG

    bank = registry.make("residual_bank", sensed_leg, **SHORT_BANK)
    meas = measurements_of(short_run(fault, noise=True, urdf=str(SENSED_LEG)).trace)
    assert meas.supply_pressure is not None
    isolated = [a for a in bank.diagnose(meas) if a.isolated]
    assert isolated
    first = isolated[0]
    assert (first.fault_type, first.location, first.mode) == expected[:3]
    if expected[3] is not None:
        assert first.magnitude == pytest.approx(expected[3], rel=0.2)


def test_a_healthy_run_with_a_supply_sensor_raises_no_alarm(sensed_leg):
    from short_scenarios import SENSED_LEG

    bank = registry.make("residual_bank", sensed_leg, **SHORT_BANK)
    meas = measurements_of(short_run(noise=True, urdf=str(SENSED_LEG)).trace)
    assert bank.diagnose(meas) == ()


def test_the_runs_own_noise_is_read_from_second_differences():
    from hydftc.diagnosers.residual_bank import measured_noise

    rng = np.random.default_rng(0)
    t = np.arange(5000) * 2.0e-4  # [s], 1 s at the controller rate
    y = np.c_[0.5 * np.sin(2 * np.pi * t) + rng.normal(0.0, 1e-4, t.size),  # [rad]
              1e7 + 1e6 * np.sin(6 * t) + rng.normal(0.0, 6e4, t.size),  # [Pa]
              np.full(t.size, 1.6e7)]  # a noise-free constant
    burst = y.copy()
    burst[:1000, 0] += rng.normal(0.0, 5e-3, 1000)  # a burst over a fifth of the run
    np.testing.assert_allclose(measured_noise(y, t)[:2], [1e-4, 6e4], rtol=0.05)
    assert measured_noise(y, t)[2] == 0.0
    assert measured_noise(burst, t)[0] == pytest.approx(1e-4, rel=0.05)
