"""Fault profiles, composition and the sensor model of `hydftc.faults.table`, on known answers."""

import math

import numpy as np
import pytest

from hydftc.faults import fault_table, parse_faults
from hydftc.faults.channels import (
    CHANNEL_CODES,
    INTERNAL_LEAKAGE,
    N_PLANT_CHANNELS,
    VALVE_GAIN_LOSS,
)
from hydftc.faults.table import (
    apply_sensor_faults,
    channel_value,
    effect_value,
    intermittent_on,
    plant_fault_terms,
    record_fault_values,
    unit_hash,
)
from hydftc.scenario.profiles import profile_value

BASE = {"profile": "step", "onset": 1.0, "rate": 0.5, "duration": 1.0, "period": 1.0,
        "duty": 0.5, "seed": 0}


def faults_of(*entries):
    return parse_faults([{**BASE, **entry} for entry in entries])


def test_exponential_leakage_value_is_the_profile_to_the_bit(leg):
    (fault,) = faults_of({"type": "internal_leakage", "actuator": "hip_cylinder",
                          "profile": "exponential", "magnitude": 1.5e-9, "onset": 40.0})
    table = fault_table((fault,), leg)
    for t in np.linspace(0.0, 200.0, 1001):
        expected = profile_value(3, 40.0, 1.5e-9, 0.5, t)
        assert effect_value(table, 0, t) == expected
        assert channel_value(table, INTERNAL_LEAKAGE, 0, t) == expected
    assert channel_value(table, INTERNAL_LEAKAGE, 1, 50.0) == 0.0


def test_faults_on_one_actuator_compose(leg):
    faults = faults_of(
        {"type": "internal_leakage", "actuator": "knee_cylinder", "magnitude": 1e-9},
        {"type": "internal_leakage", "actuator": "knee_cylinder", "magnitude": 2e-9},
        {"type": "valve_gain_loss", "actuator": "knee_cylinder", "magnitude": 0.8},
        {"type": "valve_gain_loss", "actuator": "knee_cylinder", "magnitude": 0.5, "onset": 3},
    )
    table = fault_table(faults, leg)
    terms = np.zeros((N_PLANT_CHANNELS, leg.n))
    plant_fault_terms(table, 2.0, terms)
    assert terms[INTERNAL_LEAKAGE, 1] == pytest.approx(3e-9, rel=1e-15)
    assert terms[VALVE_GAIN_LOSS, 1] == pytest.approx(0.8, rel=1e-15)
    assert terms[VALVE_GAIN_LOSS, 0] == 1.0
    plant_fault_terms(table, 4.0, terms)
    assert terms[VALVE_GAIN_LOSS, 1] == pytest.approx(0.4, rel=1e-15)


def test_ramp_and_drift_profiles(leg):
    faults = faults_of(
        {"type": "valve_bias", "actuator": "hip_cylinder", "profile": "ramp", "duration": 2.0,
         "magnitude": 0.4},
        {"type": "position_sensor", "joint": leg.joint_names[0], "mode": "drift",
         "magnitude": 0.01},
    )
    table = fault_table(faults, leg)
    out = np.zeros(2)
    record_fault_values(table, 2.0, out)
    assert out == pytest.approx([0.2, 0.01])
    record_fault_values(table, 11.0, out)
    assert out == pytest.approx([0.4, 0.1])
    record_fault_values(table, 0.5, out)
    assert list(out) == [0.0, 0.0]


def test_unit_hash_is_uniform_and_reproducible():
    draws = np.array([unit_hash(7, k) for k in range(20000)])
    assert draws.min() >= 0.0 and draws.max() < 1.0
    assert abs(draws.mean() - 0.5) < 0.01 and abs(draws.var() - 1 / 12) < 0.003
    assert unit_hash(7, 3) == unit_hash(7, 3) != unit_hash(8, 3)


@pytest.mark.parametrize("duty", [0.1, 0.5, 0.9])
def test_intermittent_duty_cycle_is_exact(duty):
    period, onset = 0.5, 2.0
    t = np.arange(0.0, 102.0, 1e-4) + 0.5e-4
    on = np.array([intermittent_on(onset, period, duty, 3, x) for x in t])
    assert not on[t < onset].any()
    assert on[t >= onset].mean() == pytest.approx(duty, abs=2e-3)
    # one contiguous on-interval per period, at a seeded offset that differs between periods
    starts = t[1:][np.diff(on.astype(int)) == 1]
    assert len(starts) == pytest.approx(200, abs=1)
    offsets = (starts - onset) % period
    assert np.std(offsets) > 0.0 if duty < 0.9 else True


def _sensor(leg, *entries, t=5.0, held=None):
    table = fault_table(faults_of(*entries), leg)
    y = np.array([0.1, 1.2, 8e6, 7e6, 4e6, 5e6])
    held = np.full(6, np.nan) if held is None else held
    apply_sensor_faults(table, t, held, y)
    return y, held


def test_position_bias_and_pressure_gain(leg):
    y, held = _sensor(
        leg,
        {"type": "position_sensor", "joint": leg.joint_names[1], "magnitude": 0.02},
        {"type": "pressure_sensor", "actuator": "hip_cylinder", "chamber": "rod", "mode": "gain",
         "magnitude": -0.1},
        {"type": "pressure_sensor", "actuator": "knee_cylinder", "chamber": "cap",
         "magnitude": 2e5},
    )
    assert list(y) == [0.1, 1.2 + 0.02, 8e6, 7e6 + 2e5, 4e6 * 0.9, 5e6]
    assert list(held) == list(y)


def test_stuck_sensor_holds_the_last_value(leg):
    entry = {"type": "pressure_sensor", "actuator": "hip_cylinder", "mode": "stuck"}
    y, held = _sensor(leg, entry, t=0.5)  # before onset: measures, remembers
    assert y[2] == 8e6 and held[2] == 8e6
    held[2] = 6.5e6  # the value of the last sample before the onset
    y, _ = _sensor(leg, entry, t=1.5, held=held)
    assert y[2] == 6.5e6 and y[3] == 7e6


def test_sensor_faults_leave_other_channels_to_the_bit(leg):
    y, _ = _sensor(leg, {"type": "position_sensor", "joint": leg.joint_names[0],
                         "magnitude": 0.0})
    assert list(y) == [0.1, 1.2, 8e6, 7e6, 4e6, 5e6]


def test_fault_target_errors_name_entry_and_allowed(leg):
    bad = [
        ({"type": "internal_leakage", "actuator": "elbow", "magnitude": 1e-9},
         r"faults\[0\]\.actuator = 'elbow' .* actuators of hyq_leg: hip_cylinder, "
         "knee_cylinder"),
        ({"type": "supply_pressure_drop", "supply": "second", "magnitude": 1e6},
         r"faults\[0\]\.supply = 'second' .* supplies of hyq_leg: main"),
        ({"type": "supply_pressure_drop", "magnitude": 1e6, "supply": "", "actuator": ""},
         r"give exactly one of supply"),
        ({"type": "supply_pressure_drop", "supply": "main", "magnitude": 5e7},
         r"faults\[0\]\.magnitude = 50000000\.0 .* a drop below Ps - Pr"),
        ({"type": "position_sensor", "joint": "elbow", "mode": "bias"},
         r"faults\[0\]\.joint = 'elbow' .* joints of hyq_leg"),
        ({"type": "valve_bias", "actuator": "hip_cylinder", "magnitude": 100.0},
         r"\|bias\| <= the valve's range"),
    ]
    for entry, message in bad:
        with pytest.raises(ValueError, match=message):
            fault_table(faults_of({"actuator": "", "supply": "", **entry}), leg)


def test_supply_drop_on_the_shared_supply_reaches_every_actuator(leg):
    table = fault_table(faults_of({"type": "supply_pressure_drop", "supply": "main",
                                   "actuator": "", "magnitude": 2e6}), leg)
    assert list(table.row) == [0, 1] and list(table.magnitude) == [2e6, 2e6]
    assert math.isclose(channel_value(table, CHANNEL_CODES["supply_drop"], 1, 3.0), 2e6)
