"""The fault-catalogue report from a results table (`hydftc.studies.sweep.catalogue`)."""

import math

import pandas as pd

from hydftc.studies.sweep.catalogue import (
    confusion_table,
    is_catalogue,
    outcome_table,
    verdict_counts,
)


def _row(controller, kind, target, magnitude, verdict, alarms, mode=None):
    return {"status": "ok", "controller": controller, "fault_type": kind, "fault_mode": mode,
            "fault_target": target, "fault_magnitude": magnitude, "fault_verdict": verdict,
            "fault_alarms": alarms, "fault_alarm_delay": 0.5 if alarms != "none" else math.nan,
            "fault_peak_joint1": 1.0, "healthy_joint1_rmse": 0.1, "faulty_joint1_rmse": 0.2,
            "detection_status_hip": "quiet", "detection_status_knee": "quiet"}


TABLE = pd.DataFrame([
    _row("proposed", "internal_leakage", "knee", 1e-9, "detected", "knee"),
    _row("proposed", "valve_bias", "knee", 0.2, "misdiagnosis", "hip"),
    _row("proposed", "position_sensor", "knee_fe position sensor", 0.01, "misdiagnosis", "knee",
         "bias"),
    _row("proposed", "position_sensor", "knee_fe position sensor", 0.01, "no_alarm", "none",
         "drift"),
    _row("bc2", "internal_leakage", "knee", 1e-9, "missed", "none"),
])


def test_only_typed_studies_are_catalogues():
    assert is_catalogue(TABLE)
    assert not is_catalogue(TABLE[TABLE["fault_type"] == "internal_leakage"])


def test_confusion_table_places_each_alarm():
    table = confusion_table(TABLE, "proposed")
    assert table.loc["internal_leakage", "alarm on the faulty actuator"] == 1
    assert table.loc["valve_bias", "alarm on another actuator only"] == 1
    assert table.loc["position_sensor", "alarm (joint sensor or supply fault)"] == 1
    assert table.loc["position_sensor", "no alarm"] == 1


def test_verdicts_and_cases():
    counts = verdict_counts(TABLE)
    assert counts.loc["proposed", "misdiagnosis"] == 2 and counts.loc["bc2", "missed"] == 1
    cases = outcome_table(TABLE, ["joint1"])
    assert "position_sensor bias, knee_fe position sensor 0.01" in cases.index
    detected = cases.loc["internal_leakage, knee 1e-09", "proposed: detector"]
    assert detected == "detected, knee +0.50 s"
