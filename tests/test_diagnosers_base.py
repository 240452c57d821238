"""The diagnosers' input, output and parameter schema (hydftc.diagnosers.base)."""

import dataclasses
import math

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.core.schema import Field, positive
from hydftc.diagnosers import UNKNOWN, Alarm, Diagnoser, Measurements, check_measurements
from hydftc.diagnosers.base import check_parameters


def _measurements(n_samples=5, n=2, n_v=2, **changes):
    t = np.arange(n_samples) * 1e-3
    base = Measurements(t, np.zeros((n_samples, n)), np.ones((n_samples, n_v)),
                        np.ones((n_samples, n_v)), np.zeros((n_samples, n_v)))
    return base._replace(**changes)


def test_measurements_hold_what_a_controller_sees_and_nothing_of_the_truth():
    assert Measurements._fields == ("time", "q", "p1", "p2", "u", "supply_pressure", "switch")
    truth_words = ("true", "state", "velocity", "fault", "disturbance", "leakage")
    assert not [f for f in Measurements._fields if any(w in f for w in truth_words)]


def test_check_measurements_accepts_and_names_the_bad_field(leg):
    checked = check_measurements(_measurements(), leg)
    assert checked.q.dtype == float and checked.supply_pressure is None
    with pytest.raises(ConfigError, match=r"measurements\.p2 has shape \(5, 3\); expected "
                       r"\(5, 2\)"):
        check_measurements(_measurements(p2=np.ones((5, 3))), leg)
    bad = np.ones((5, 2))
    bad[3, 1] = np.nan
    with pytest.raises(ConfigError, match=r"measurements\.u is not finite at sample 3"):
        check_measurements(_measurements(u=bad), leg)
    with pytest.raises(ConfigError, match=r"measurements\.time: need an increasing"):
        check_measurements(_measurements(time=np.zeros(5)), leg)


def test_alarm_is_frozen_and_says_whether_it_isolates():
    alarm = Alarm(1.0, "valve_bias", "knee_cylinder", 0.2, 0.97, "internal_leakage knee", 0.4)
    assert alarm.isolated and alarm.mode == ""
    with pytest.raises(dataclasses.FrozenInstanceError):
        alarm.time = 2.0  # type: ignore[misc]
    assert not Alarm(1.0, UNKNOWN, "", math.nan, 0.5, "", math.nan).isolated


class _Toy(Diagnoser):
    name = "toy"
    parameters = {"gain": positive("-", 1.0), "mode": Field("str", "a", choices=("a", "b")),
                  "window": Field("floats", [0.0, 1.0], "s", 0.0, length=2),
                  "count": Field("int", 1, "", 1, 10), "on": Field("bool", True)}

    def diagnose(self, measurements):
        return ()


def test_a_diagnoser_validates_its_parameters(leg):
    toy = _Toy(leg, gain=2.0, window=[0.5, 1.5])
    assert toy.params == {"gain": 2.0, "mode": "a", "window": [0.5, 1.5], "count": 1, "on": True}
    with pytest.raises(ConfigError, match=r"^diagnoser toy: unknown parameter 'gian'; "
                       r"parameters: gain, mode, window, count, on; did you mean 'gain'\?$"):
        _Toy(leg, gian=2.0)
    with pytest.raises(ConfigError, match=r"^diagnoser toy\.gain = -1\.0 - is out of range; "
                       r"allowed \(0, inf\] -$"):
        _Toy(leg, gain=-1.0)
    with pytest.raises(ConfigError, match=r"toy\.mode = 'c' is not allowed; one of 'a', 'b'"):
        _Toy(leg, mode="c")
    with pytest.raises(ConfigError, match=r"toy\.window = \[1\.0\] must be a list of 2"):
        _Toy(leg, window=[1.0])
    with pytest.raises(ConfigError, match=r"toy\.count = 1\.5 must be a number"):
        _Toy(leg, count=1.5)
    with pytest.raises(ConfigError, match=r"toy\.on = 1 must be true or false"):
        _Toy(leg, on=1)


def test_a_required_parameter_must_be_given():
    with pytest.raises(ConfigError, match=r"^x: parameter 'k' is required \(\(0, inf\] 1/s\)$"):
        check_parameters("x", {"k": positive("1/s")}, {})
