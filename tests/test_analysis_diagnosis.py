"""Recorded runs as diagnoser input, and the scores (hydftc.analysis.diagnosis)."""

import math

import numpy as np
import pytest
from diagnosis_runs import ONSET, PRESSURE_NOISE, short_run

from hydftc.analysis.diagnosis import (
    MEASURED_FIELDS,
    diagnose_trace,
    fault_truth,
    measurements_of,
    score,
)
from hydftc.core.errors import ConfigError
from hydftc.diagnosers import Alarm

BIAS = 0.01  # [rad]
POSITION_BIAS = (("type", "position_sensor"), ("joint", "knee_fe"), ("mode", "bias"),
                 ("profile", "step"), ("onset", ONSET), ("magnitude", BIAS))


def test_a_diagnoser_sees_the_biased_position_the_controller_saw(leg):
    """The adapter reads the measured channels only: after the onset q is the biased one."""
    trace = short_run(POSITION_BIAS).trace
    meas = measurements_of(trace)
    np.testing.assert_array_equal(meas.q, trace.measured_position)
    np.testing.assert_array_equal(meas.p1, trace.measured_pressure_cap)
    after = trace.time >= ONSET - 1e-9  # the step acts from its onset on
    np.testing.assert_allclose(meas.q[after, 1] - trace.position[after, 1], BIAS, atol=1e-12)
    np.testing.assert_allclose(meas.q[~after, 1], trace.position[~after, 1], atol=1e-12)
    np.testing.assert_array_equal(meas.q[:, 0], trace.position[:, 0])  # hip: no noise here
    assert set(MEASURED_FIELDS).isdisjoint({"position", "velocity", "pressure_cap",
                                            "pressure_rod", "fault_value", "leakage_true",
                                            "matched_true", "mismatched_true"})


def test_the_adapter_reads_nothing_but_the_measured_fields(leg):
    """Poison every other field of the trace: the measurements do not change."""
    trace = short_run(POSITION_BIAS).trace
    poisoned = trace._replace(**{f: np.full_like(getattr(trace, f), np.nan)
                                 for f in trace._fields if f not in MEASURED_FIELDS})
    for a, b in zip(measurements_of(trace), measurements_of(poisoned), strict=True):
        if a is not None:
            np.testing.assert_array_equal(a, b)


def test_the_supply_sensor_reads_the_drop_and_its_own_bias_and_noise():
    """Ps at each port: nominal less the supply drop, plus the sensor's bias and noise."""
    from short_scenarios import SENSED_LEG

    drop = (("type", "supply_pressure_drop"), ("supply", "main"), ("profile", "step"),
            ("onset", ONSET), ("magnitude", 2.0e6))
    bias = (("type", "supply_sensor"), ("actuator", "knee_cylinder"), ("mode", "bias"),
            ("profile", "step"), ("onset", ONSET), ("magnitude", 5.0e5))
    trace = short_run(drop, urdf=str(SENSED_LEG), faults=(bias,)).trace
    after = trace.time >= ONSET - 1e-9
    ps = trace.measured_supply_pressure  # (R, 2) [Pa]
    np.testing.assert_allclose(ps[~after], 16e6, rtol=1e-15)
    np.testing.assert_allclose(ps[after, 0], 14e6, rtol=1e-15)
    np.testing.assert_allclose(ps[after, 1], 14.5e6, rtol=1e-15)
    np.testing.assert_array_equal(measurements_of(trace).supply_pressure, ps)
    noisy = short_run(urdf=str(SENSED_LEG), noise=True).trace.measured_supply_pressure
    assert np.std(noisy - 16e6) == pytest.approx(PRESSURE_NOISE, rel=0.1)
    plain = short_run().trace  # the paper's leg: no sensor, no column, no diagnoser input
    assert np.isnan(plain.measured_supply_pressure).all()
    assert measurements_of(plain).supply_pressure is None


def test_a_record_without_measured_channels_is_refused(leg):
    trace = short_run().trace
    old = trace._replace(measured_position=np.full_like(trace.measured_position, np.nan))
    with pytest.raises(ConfigError, match="no measured channels recorded"):
        measurements_of(old)


def test_leakage_only_on_a_recorded_run_reads_its_flags(leg):
    """The paper's detector on a run without fault and without noise: no flag, no alarm."""
    assert diagnose_trace(short_run().trace, leg, "leakage_only") == ()


def test_scores_against_the_fault():
    truth = fault_truth(dict(POSITION_BIAS))
    assert truth == ("position_sensor", "knee_fe", "bias", ONSET)
    assert fault_truth(None).fault_type == "none"
    trace = short_run(POSITION_BIAS).trace
    alarms = (Alarm(ONSET - 0.2, "unknown", "", math.nan, 0.5, "", math.nan),
              Alarm(ONSET + 0.1, "unknown", "", math.nan, 0.5, "", math.nan),
              Alarm(ONSET + 0.2, "position_sensor", "knee_fe", 0.009, 0.95, "valve_bias knee", 0.5,
                    "bias"))
    s = score(alarms, truth, trace)
    assert s.false_alarms == 1 and s.correct and s.diagnosed == "position_sensor knee_fe (bias)"
    assert s.detection_delay == pytest.approx(0.1) and s.isolation_delay == pytest.approx(0.2)
    assert s.true_magnitude == pytest.approx(BIAS)
    assert score((), truth, trace).diagnosed == "none"
