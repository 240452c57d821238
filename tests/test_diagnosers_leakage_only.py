"""The paper's detector as a diagnoser (hydftc.diagnosers.leakage_only)."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.diagnosers import Measurements, registry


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
