"""Alarm rows as compiled code writes them, and their decoding (hydftc.diagnosers.alarms)."""

import math

import numpy as np
import pytest

from hydftc.diagnosers.alarms import (
    ALARM_FIELDS,
    ALARM_SIZE,
    FAULT_TYPES,
    MODES,
    decode_alarm,
    decode_alarms,
    empty_alarm,
    location_code,
    location_names,
    type_code,
)
from hydftc.faults import fault_types


def test_the_codes_cover_the_catalogue_and_unknown():
    assert set(FAULT_TYPES[:-1]) <= set(fault_types.names())
    assert FAULT_TYPES[-1] == "unknown" and MODES[0] == ""
    assert ALARM_SIZE == len(ALARM_FIELDS) == 9


def test_every_location_of_the_leg_has_one_code(leg):
    names = location_names(leg)
    assert names == ("hip_cylinder", "knee_cylinder", "hip_cylinder cap", "hip_cylinder rod",
                     "knee_cylinder cap", "knee_cylinder rod", "hip_fe", "knee_fe",
                     "supply main")
    assert [location_code(leg, n) for n in names] == list(range(len(names)))
    with pytest.raises(ValueError):
        location_code(leg, "elbow_cylinder")


def _row(time, kind, location, mode="", magnitude=math.nan, runner=("", "")):
    row = empty_alarm()
    row[:6] = time, type_code(kind), location, MODES.index(mode), magnitude, 0.95
    if runner[0]:
        row[6:] = type_code(runner[0]), runner[1], 0.4
    return row


def test_a_row_decodes_into_the_alarm_it_encodes(leg):
    row = _row(2.5, "pressure_sensor", location_code(leg, "knee_cylinder rod"), "bias", 1.6e6,
               ("internal_leakage", location_code(leg, "knee_cylinder")))
    alarm = decode_alarm(leg, row)
    assert (alarm.time, alarm.fault_type, alarm.location, alarm.mode, alarm.magnitude) == (
        2.5, "pressure_sensor", "knee_cylinder rod", "bias", 1.6e6)
    assert alarm.runner_up == "internal_leakage knee_cylinder"
    assert (alarm.explained, alarm.runner_up_explained) == (0.95, 0.4)
    assert decode_alarm(leg, empty_alarm()) is None


def test_decoding_yields_one_alarm_per_change_of_verdict(leg):
    leak = _row(1.0, "internal_leakage", 1)
    unknown = _row(1.5, "unknown", -1)
    rows = np.array([empty_alarm(), leak, leak, unknown, unknown, empty_alarm(), leak])
    alarms = decode_alarms(leg, rows)
    assert [(a.time, a.fault_type, a.location) for a in alarms] == [
        (1.0, "internal_leakage", "knee_cylinder"), (1.5, "unknown", ""),
        (1.0, "internal_leakage", "knee_cylinder")]  # cleared, then raised again
    assert not alarms[1].isolated
