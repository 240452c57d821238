"""The paper's detector as a diagnoser (hydftc.diagnosers.leakage_only)."""

import types

import numpy as np
import pytest

from hydftc.compiler.diagnosers import diagnoser_step
from hydftc.core.errors import ConfigError
from hydftc.diagnosers import Measurements, registry
from hydftc.diagnosers.alarms import decode_alarms, empty_alarm


def _measurements(switch):
    t = np.arange(6) * 0.5
    zeros = np.zeros((6, 2))
    return Measurements(t, zeros, zeros + 1e6, zeros + 1e6, zeros, switch=switch)


def test_every_rising_flag_is_an_internal_leak_of_its_actuator(leg):
    switch = np.zeros((6, 2))
    switch[4:, 1] = 1.0  # knee from 2.0 s
    switch[2:, 0] = 1.0  # hip from 1.0 s
    alarms = registry.make("leakage_only", leg).diagnose(_measurements(switch))
    assert [(a.time, a.fault_type, a.location) for a in alarms] == [
        (1.0, "internal_leakage", "hip_cylinder"), (2.0, "internal_leakage", "knee_cylinder")]
    assert registry.make("leakage_only", leg).diagnose(_measurements(np.zeros((6, 2)))) == ()


def test_without_recorded_flags_it_says_so(leg):
    with pytest.raises(ConfigError, match=r"leakage_only: measurements\.switch is None"):
        registry.make("leakage_only", leg).diagnose(_measurements(None))


def _online(leg, measurements):
    """The compiled form's alarm rows, sample by sample, on the same flags."""
    context = types.SimpleNamespace(robot=leg)
    diagnoser = registry.make("leakage_only", leg).compiled(context)
    alarm, rows = empty_alarm(), []
    for k, t in enumerate(measurements.time):
        row = [np.ascontiguousarray(a[k]) for a in measurements[1:5]]
        diagnoser_step(diagnoser, float(t), *row, np.full(2, np.nan),
                       np.ascontiguousarray(measurements.switch[k]), alarm)
        rows.append(alarm.copy())
    return np.array(rows)


def test_in_the_loop_it_reports_what_it_reports_offline(leg):
    switch = np.zeros((6, 2))
    switch[4:, 1] = 1.0
    switch[2:, 0] = 1.0
    meas = _measurements(switch)
    offline = registry.make("leakage_only", leg).diagnose(meas)
    online = decode_alarms(leg, _online(leg, meas))

    def key(alarms):
        return [(a.time, a.fault_type, a.location, a.mode, np.isnan(a.magnitude)) for a in alarms]

    assert key(online) == key(offline) and len(offline) == 2
    assert np.isnan(_online(leg, _measurements(np.zeros((6, 2))))).all()
