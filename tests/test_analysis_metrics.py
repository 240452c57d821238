"""Metrics on synthetic traces with closed-form answers."""

import math

import numpy as np
import pytest

from hydftc.analysis.metrics import (
    RunMetrics,
    detect,
    fault_onsets,
    fault_outcomes,
    identify,
    run_metrics,
    transient_peak,
    window_stats,
)
from hydftc.core.errors import ConfigError
from hydftc.diagnosers.alarms import ALARM_SIZE
from hydftc.simulation.trace import MEASURED_SIGNALS, Trace

NAMES = ("hip_cylinder", "knee_cylinder")
PERIOD = 1e-3  # [s] synthetic controller period
RECORD = 1e-2  # [s] synthetic record period


def make_trace(duration: float, error, switch, c_hat, c_true) -> Trace:
    """A Trace whose error / switch / leakage columns are functions of time."""
    t_err = np.arange(0.0, duration, PERIOD)
    t_rec = np.arange(0.0, duration, RECORD)
    rec = {name: np.zeros((t_rec.size, 2)) for name in Trace._fields[1:14]}
    rec["switch"] = switch(t_rec)
    rec["leakage_estimate"] = c_hat(t_rec)
    rec["leakage_true"] = c_true(t_rec)
    measured = {name: np.zeros((t_rec.size, 2)) for name in MEASURED_SIGNALS}
    return Trace(time=t_rec, **rec, fault_value=np.zeros((t_rec.size, 0)), **measured,
                 contact_force=np.zeros((t_rec.size, 0)),
                 alarm=np.full((t_rec.size, ALARM_SIZE), np.nan), error_time=t_err,
                 error=error(t_err))


def config(faults, healthy=(0.0, 1.0), faulty=(1.0, 2.0), transient=0.5) -> dict:
    return {
        "faults": [{"actuator": a, "onset": t, "magnitude": 1e-9} for a, t in faults],
        "metrics": {"healthy_window": list(healthy), "faulty_window": list(faulty),
                    "transient_window": transient},
    }


def test_constant_error():
    t = np.arange(0.0, 1.0, PERIOD)
    error = np.column_stack([np.full(t.size, -0.01), np.full(t.size, 0.02)])
    stats = window_stats(t, error, (0.2, 0.8))
    for s, value in zip(stats, (0.01, 0.02), strict=True):
        deg = math.degrees(value)
        assert s.max == pytest.approx(deg)
        assert s.mean == pytest.approx(deg)
        assert s.rmse == pytest.approx(deg)
        assert s.std == pytest.approx(0.0, abs=1e-12)


def test_sine_error_closed_forms():
    # |A sin(w t)| over whole periods: max A, mean 2A/pi, rms A/sqrt(2).
    amplitude, omega = 0.003, 2.0 * np.pi * 5.0  # [rad], [rad/s]: 5 periods per second
    t = np.arange(0.0, 2.0, 1e-5)
    error = amplitude * np.column_stack([np.sin(omega * t), np.cos(omega * t)])
    a = math.degrees(amplitude)
    for s in window_stats(t, error, (0.0, 2.0)):
        assert s.max == pytest.approx(a, rel=1e-6)
        assert s.mean == pytest.approx(2 * a / math.pi, rel=1e-6)
        assert s.rmse == pytest.approx(a / math.sqrt(2), rel=1e-6)
        assert s.std == pytest.approx(a * math.sqrt(0.5 - 4 / math.pi**2), rel=1e-5)


def test_rmse_identity_on_random_samples():
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 1.0, PERIOD)
    error = rng.normal(0.001, 0.004, size=(t.size, 3))
    for s in window_stats(t, error, (0.1, 0.9)):
        assert s.rmse**2 == pytest.approx(s.mean**2 + s.std**2, rel=1e-12)


def test_window_is_half_open():
    t = np.arange(0.0, 1.0, 0.1)  # samples 0.0, 0.1, ..., 0.9
    error = np.radians(np.column_stack([np.arange(10.0)]))  # e_k = k degrees
    (s,) = window_stats(t, error, (0.2, 0.5))  # k = 2, 3, 4 (0.5 excluded)
    assert s.samples == 3
    assert s.max == pytest.approx(4.0)
    assert s.mean == pytest.approx(3.0)


def test_empty_window_is_an_error():
    t = np.arange(0.0, 1.0, PERIOD)
    with pytest.raises(ConfigError, match="metrics.faulty_window .* holds no controller sample"):
        window_stats(t, np.zeros((t.size, 1)), (2.0, 3.0), "faulty_window")


def test_detection_delay_and_false_alarm():
    t = np.arange(0.0, 10.0, 0.5)
    switch = (t >= 4.5).astype(float)
    det = detect("a", t, switch, onset=4.0)
    assert (det.status, det.detection_time, det.false_alarm) == ("detected", 4.5, False)
    assert det.delay == pytest.approx(0.5)
    early = detect("a", t, switch, onset=6.0)
    assert (early.status, early.false_alarm, early.delay) == ("false_alarm", True, None)
    healthy = detect("b", t, switch, onset=None)
    assert healthy.false_alarm and healthy.status == "false_alarm"


def test_detection_missed_quiet_and_always_on():
    t = np.arange(0.0, 10.0, 0.5)
    zeros, ones = np.zeros(t.size), np.ones(t.size)
    assert detect("a", t, zeros, 4.0).status == "missed"
    assert detect("a", t, zeros, None).status == "quiet"
    always = detect("a", t, ones, 4.0)  # BCA: switch 1 from t = 0
    assert always.status == "not_applicable"
    assert (always.detection_time, always.delay, always.false_alarm) == (None, None, False)


def test_identification_error():
    t = np.arange(0.0, 2.0, RECORD)
    c_true = np.full(t.size, 1e-9)
    c_hat = np.where(np.arange(t.size) % 2 == 0, 1.1e-9, 0.7e-9)  # mean 0.9e-9, |err| 0.1/0.3
    ident = identify("a", t, c_hat, c_true, np.ones(t.size), (0.0, 2.0))
    assert ident.absolute == pytest.approx(0.2e-9)
    assert ident.relative == pytest.approx(0.2)
    assert ident.mean_relative == pytest.approx(-0.1)
    # Identifier out of the loop somewhere in the window (BC2, or before detection): None.
    assert identify("a", t, c_hat, c_true, (t >= 1.0).astype(float), (0.5, 2.0)) is None
    no_fault = identify("a", t, c_hat, np.zeros(t.size), np.ones(t.size), (0.0, 2.0))
    assert no_fault.relative is None and no_fault.absolute == pytest.approx(0.9e-9)


def test_transient_peak():
    t = np.arange(0.0, 3.0, PERIOD)
    error = np.radians(np.column_stack([t, -2 * t]))  # |e| grows with t [deg]
    peak = transient_peak("a", t, error, onset=1.0, span=0.5)
    assert peak.peaks[0] == pytest.approx(1.499)
    assert peak.peaks[1] == pytest.approx(2 * 1.499)
    assert transient_peak("a", t, error, 5.0, 0.5).peaks == (None, None)


def test_fault_onsets_use_actuator_order():
    cfg = config([("knee_cylinder", 3.0)])
    assert fault_onsets(cfg, NAMES) == (None, 3.0)
    with pytest.raises(ConfigError, match="faults\\[0\\].actuator = 'elbow'"):
        fault_onsets(config([("elbow", 1.0)]), NAMES)


def synthetic_run() -> RunMetrics:
    trace = make_trace(
        3.0,
        error=lambda t: 0.001 * np.column_stack([np.ones_like(t), 1 + (t >= 1.0)]),
        switch=lambda t: np.column_stack([t >= 1.2, t >= 0.5]).astype(float),
        c_hat=lambda t: np.column_stack([np.full_like(t, 1e-9), np.zeros_like(t)]),
        c_true=lambda t: np.column_stack([np.where(t >= 1.0, 1e-9, 0.0), np.zeros_like(t)]),
    )
    cfg = config([("hip_cylinder", 1.0)], faulty=(1.5, 2.5))
    return run_metrics(trace, cfg, NAMES, 2.0, 1.5)


def test_run_metrics_layout():
    d = synthetic_run().to_dict()
    assert set(d) == {"healthy", "faulty", "detection", "identification", "transient_peak",
                      "observers", "fault_outcomes", "transient", "wall_time",
                      "real_time_factor"}
    (outcome,) = d["fault_outcomes"]
    assert outcome["verdict"] == "detected" and outcome["alarms"] == {"hip_cylinder": 1.2}
    assert set(d["healthy"]) == {"joint1", "joint2"}
    assert set(d["healthy"]["joint1"]) == {"max", "mean", "std", "rmse"}
    assert d["faulty"]["joint2"]["mean"] == pytest.approx(math.degrees(0.002))
    hip, knee = d["detection"]["hip_cylinder"], d["detection"]["knee_cylinder"]
    assert hip["status"] == "detected" and hip["delay"] == pytest.approx(0.2)
    assert knee["status"] == "false_alarm" and knee["false_alarm"]
    assert d["identification"]["hip_cylinder"]["relative"] == pytest.approx(0.0)
    assert set(d["transient_peak"]) == {"hip_cylinder"}
    assert d["transient_peak"]["hip_cylinder"]["joint2"] == pytest.approx(math.degrees(0.002))
    assert (d["wall_time"], d["real_time_factor"]) == (2.0, 1.5)


def test_run_metrics_checks_actuator_count():
    trace = make_trace(3.0, lambda t: np.zeros((t.size, 2)), lambda t: np.zeros((t.size, 2)),
                       lambda t: np.zeros((t.size, 2)), lambda t: np.zeros((t.size, 2)))
    with pytest.raises(ConfigError, match="1 actuator names given for a trace of 2 valves"):
        run_metrics(trace, config([]), NAMES[:1])


def _outcome(faults, switch):
    trace = make_trace(
        3.0, error=lambda t: 0.001 * np.column_stack([np.ones_like(t), np.ones_like(t)]),
        switch=switch, c_hat=lambda t: np.zeros((t.size, 2)),
        c_true=lambda t: np.zeros((t.size, 2)),
    )
    cfg = config([], faulty=(2.0, 3.0))
    cfg["faults"] = faults
    return [o.verdict for o in fault_outcomes(trace, cfg, NAMES)]


def test_fault_outcomes_name_misdiagnoses_and_unreached_faults():
    bias = {"type": "valve_bias", "actuator": "knee_cylinder", "onset": 1.0, "magnitude": 0.2}
    leak = {"type": "internal_leakage", "actuator": "hip_cylinder", "onset": 1.0,
            "magnitude": 1e-9}
    late = {**leak, "onset": 5.0}
    knee_alarm = lambda t: np.column_stack([np.zeros_like(t), t >= 1.5]).astype(float)  # noqa
    quiet = lambda t: np.zeros((t.size, 2))  # noqa
    assert _outcome([bias], knee_alarm) == ["misdiagnosis"]
    assert _outcome([bias], quiet) == ["no_alarm"]
    assert _outcome([leak], knee_alarm) == ["misisolated"]
    assert _outcome([leak], quiet) == ["missed"]
    assert _outcome([late], knee_alarm) == ["not_reached"]
    assert _outcome([{**leak, "magnitude": 0.0}], knee_alarm) == ["false_alarm"]
    assert _outcome([{**leak, "magnitude": 0.0}], quiet) == ["quiet"]


def test_alarm_after_another_fault_type_is_a_misdiagnosis():
    t = np.arange(0.0, 3.0, RECORD)
    det = detect("knee_cylinder", t, (t >= 1.5).astype(float), None, other_onset=1.0)
    assert det.status == "misdiagnosis" and not det.false_alarm
    assert detect("knee_cylinder", t, (t >= 0.5).astype(float), None, 1.0).status == "false_alarm"
def test_fault_after_the_end_is_not_reached_never_missed():
    t = np.arange(0.0, 10.0, 0.5)
    zeros = np.zeros(t.size)
    assert detect("a", t, zeros, 10.0, end=10.0).status == "not_reached"
    assert detect("a", t, zeros, 12.0, end=10.0).status == "not_reached"
    assert detect("a", t, zeros, 9.99, end=10.0).status == "missed"
    early = np.where(t >= 3.0, 1.0, 0.0)  # set before an onset that never comes
    assert detect("a", t, early, 12.0, end=10.0).status == "false_alarm"


def test_run_metrics_reports_unreached_onset_from_the_duration():
    trace = make_trace(2.0, lambda t: np.zeros((t.size, 2)), lambda t: np.zeros((t.size, 2)),
                       lambda t: np.zeros((t.size, 2)), lambda t: np.zeros((t.size, 2)))
    cfg = {**config([("hip_cylinder", 1.5), ("knee_cylinder", 2.0)]),
           "simulation": {"duration": 2.0}}
    detection = run_metrics(trace, cfg, NAMES).to_dict()["detection"]
    assert detection["hip_cylinder"]["status"] == "missed"
    assert detection["knee_cylinder"]["status"] == "not_reached"
