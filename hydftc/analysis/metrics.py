"""The paper's tracking metrics (Tables 3-6) and fault-tolerance figures of one run.

Everything here is a pure numpy function of a `Trace` and the resolved configuration.

Tracking metrics (per joint, per window):
    Over the controller samples with ``start <= t < end`` of a window (``metrics.healthy_window``,
    ``metrics.faulty_window``), of the absolute tracking error ``|e| = |q - q_d|`` in degrees:
    maximum, mean, population standard deviation (ddof=0) and RMSE. Hence
    ``rmse**2 == mean**2 + std**2``, which the paper's Tables 4-6 satisfy.

Detection (per actuator, from the record rows of ``trace.switch``):
    * A channel whose switch is already >= 0.5 at the first record row has no detection event
      (it is "always on", e.g. BCA): every detection figure is None, status "not_applicable".
    * Otherwise the detection time is the first record time with switch >= 0.5 (resolution: the
      record period); None if the switch never sets.
    * The detector watches leakage: an actuator's fault onset is that of its earliest fault of
      a type the detector is meant for (`FaultType.leakage`, i.e. internal leakage).
    * A detection is a false alarm if it comes before that onset, or on an actuator without a
      fault; after the onset of another type's fault on that actuator (and of no leakage
      fault), it is a misdiagnosis. The delay is ``detection_time - onset`` for a true
      detection.
    * Status: "detected", "missed" (fault, no detection), "false_alarm", "misdiagnosis",
      "quiet" (no fault, no detection), "not_reached" (the fault's onset is at or after the end
      of the run, ``simulation.duration``, and nothing was detected: the fault never acted) or
      "not_applicable".

Identification (per actuator, over the faulty window's record rows):
    absolute = mean |C_hat - C_t|, relative = absolute / mean C_t, mean_relative =
    (mean C_hat - mean C_t) / mean C_t (signed). Only where the identifier is in the loop: a
    channel whose switch is < 0.5 anywhere in the faulty window (e.g. BC2) has None. The relative
    figures are None where mean C_t is 0 (no fault in the window).

Transient peak (per faulty actuator, per joint):
    max |e| [deg] over the controller samples in ``[onset, onset + metrics.transient_window)``;
    None where that interval holds no sample.

Fault outcomes (per ``faults[k]``, any type): the first alarm of each actuator at or after the
fault's onset (its switch, clear just before the onset, sets), the peak |e| per joint over the
transient window after it, and a verdict (`fault_outcomes`): "detected" (a leakage fault, alarm on
its own actuator), "misisolated" (a leakage fault, alarms elsewhere only), "missed" (a leakage
fault, no alarm), "misdiagnosis" (another type, a leakage alarm), "no_alarm" (another type, no
alarm) or "not_reached" (onset at or after the end of the run); a fault of magnitude 0 (other than
a stuck-at sensor: a sweep's healthy case) is "false_alarm" with an alarm, else "quiet".
Transient response (per faulty actuator, per joint; `hydftc.analysis.transient`): peak, integral of
|e|
over the transient window and settling time back within 1.5 times the healthy maximum.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hydftc.analysis.transient import TransientResponse, transient_responses
from hydftc.core.errors import ConfigError
from hydftc.faults import Fault, fault_types, parse_faults
from hydftc.simulation.trace import Trace

#: Windows of ``[metrics]`` evaluated, in the paper's column order.
WINDOWS = ("healthy", "faulty")
#: Tracking metrics, in the order of the paper's Tables 3, 4, 5, 6.
METRICS = ("max", "mean", "std", "rmse")
#: A switch sample at or above this value counts as "set" [-] (the switch is 0/1).
SWITCH_ON = 0.5


def joint_key(index: int) -> str:
    """JSON key of joint `index` (0-based): "joint1", "joint2", ..."""
    return f"joint{index + 1}"


@dataclass(frozen=True)
class WindowStats:
    """Statistics of |e| of one joint over one window.

    Attributes:
        max: Maximum [deg].
        mean: Mean [deg].
        std: Population standard deviation [deg].
        rmse: Root mean square [deg].
        samples: Number of controller samples in the window.
    """

    max: float
    mean: float
    std: float
    rmse: float
    samples: int

    def to_dict(self) -> dict[str, float]:
        """{"max", "mean", "std", "rmse"} [deg]."""
        return {name: getattr(self, name) for name in METRICS}


@dataclass(frozen=True)
class Detection:
    """Fault detection on one actuator channel.

    Attributes:
        actuator: Actuator name.
        onset: Fault onset [s], None without a fault.
        detection_time: First time the switch set [s], None if never (or not applicable).
        delay: detection_time - onset for a true detection [s], else None.
        false_alarm: Whether the detection precedes the onset or there is no fault.
        status: "detected", "missed", "false_alarm", "misdiagnosis", "quiet", "not_reached"
            or "not_applicable".
    """

    actuator: str
    onset: float | None
    detection_time: float | None
    delay: float | None
    false_alarm: bool
    status: str

    def to_dict(self) -> dict[str, Any]:
        """The fields except the actuator name."""
        return {
            "onset": self.onset, "detection_time": self.detection_time, "delay": self.delay,
            "false_alarm": self.false_alarm, "status": self.status,
        }


@dataclass(frozen=True)
class Identification:
    """Leakage identification error on one actuator over the faulty window.

    Attributes:
        actuator: Actuator name.
        absolute: mean |C_hat - C_t| [m^3/(s sqrt(Pa))].
        relative: absolute / mean C_t [-], None where mean C_t is 0.
        mean_relative: (mean C_hat - mean C_t) / mean C_t [-], None where mean C_t is 0.
    """

    actuator: str
    absolute: float
    relative: float | None
    mean_relative: float | None

    def to_dict(self) -> dict[str, float | None]:
        """The fields except the actuator name."""
        return {
            "absolute": self.absolute, "relative": self.relative,
            "mean_relative": self.mean_relative,
        }


@dataclass(frozen=True)
class TransientPeak:
    """Peak |e| per joint in the transient window after one fault onset.

    Attributes:
        actuator: Faulty actuator name.
        onset: Its fault onset [s].
        peaks: max |e| per joint [deg] (None where the window holds no sample), (n,).
    """

    actuator: str
    onset: float
    peaks: tuple[float | None, ...]

    def to_dict(self) -> dict[str, float | None]:
        """{"onset": s, "joint1": deg, ...}."""
        return {"onset": self.onset, **{joint_key(j): p for j, p in enumerate(self.peaks)}}


@dataclass(frozen=True)
class FaultFigures:
    """Fault-tolerance figures of one run.

    Attributes:
        detection: One entry per actuator, in actuator order.
        identification: One entry per actuator (None where the identifier is not in the loop).
        transient: One entry per faulty actuator, in actuator order.
    """

    detection: tuple[Detection, ...]
    identification: tuple[Identification | None, ...]
    transient: tuple[TransientPeak, ...]

    def to_dict(self) -> dict[str, dict]:
        """{"detection", "identification", "transient_peak"}, each keyed by actuator name."""
        names = [d.actuator for d in self.detection]
        return {
            "detection": {d.actuator: d.to_dict() for d in self.detection},
            "identification": {
                name: None if i is None else i.to_dict()
                for name, i in zip(names, self.identification, strict=True)
            },
            "transient_peak": {t.actuator: t.to_dict() for t in self.transient},
        }


@dataclass(frozen=True)
class ObserverStats:
    """How large the lumped disturbances were over a window, and how well they were estimated.

    Attributes:
        mismatched_rms: RMS of the true x4 [rad/s^2].
        mismatched_error_rms: RMS of x4_hat - x4 [rad/s^2], None without an estimate.
        matched_rms: RMS of the true x5 [N/s] of the joint's valve; None where a joint has
            several valves (x5 is per valve, docs/assumptions.md A114).
        matched_error_rms: RMS of x5_hat - x5 [N/s], None without an estimate (or likewise).
    """

    mismatched_rms: float
    mismatched_error_rms: float | None
    matched_rms: float | None
    matched_error_rms: float | None

    def to_dict(self) -> dict[str, float | None]:
        """JSON layout."""
        return {
            "x4_rms": self.mismatched_rms,
            "x4_error_rms": self.mismatched_error_rms,
            "x5_rms": self.matched_rms,
            "x5_error_rms": self.matched_error_rms,
        }


@dataclass(frozen=True)
class RunMetrics:
    """All metrics of one run.

    Attributes:
        healthy: Statistics per joint over the healthy window, (n,).
        faulty: Statistics per joint over the faulty window, (n,).
        faults: Fault-tolerance figures.
        wall_time: Wall-clock time of the simulation [s], None if unknown.
        real_time_factor: Simulated seconds per wall-clock second [-], None if unknown.
        observers: Window name -> disturbance and estimation-error RMS per joint.
        outcomes: What the detector made of each ``faults[k]`` (`fault_outcomes`).
        transients: Peak, integral and settling time per faulty actuator
            (`hydftc.analysis.transient`).
    """

    healthy: tuple[WindowStats, ...]
    faulty: tuple[WindowStats, ...]
    faults: FaultFigures
    wall_time: float | None = None
    real_time_factor: float | None = None
    observers: Mapping[str, tuple[ObserverStats, ...]] = field(default_factory=dict)
    outcomes: tuple[FaultOutcome, ...] = ()
    transients: tuple[TransientResponse, ...] = ()

    def window(self, name: str) -> tuple[WindowStats, ...]:
        """The statistics of window `name` ("healthy" or "faulty")."""
        if name not in WINDOWS:
            raise KeyError(f"window {name!r} is not one of {', '.join(WINDOWS)}")
        return getattr(self, name)

    def value(self, metric: str, window: str, joint: int) -> float:
        """One cell: `metric` of joint `joint` (0-based) over `window` [deg]."""
        return getattr(self.window(window)[joint], metric)

    def to_dict(self) -> dict[str, Any]:
        """JSON layout of one run.

        {"healthy" | "faulty": {"joint1" | ...: {"max", "mean", "std", "rmse"}} [deg],
        "detection", "identification", "transient_peak" (see `FaultFigures.to_dict`),
        "transient": {ACTUATOR: {"onset", "joint1": {"peak" [deg], "integral" [deg s],
        "settling_time" [s], "bound" [deg]}, ...}}, "wall_time" [s], "real_time_factor" [-]}.
        """
        out: dict[str, Any] = {
            w: {joint_key(j): s.to_dict() for j, s in enumerate(self.window(w))} for w in WINDOWS
        }
        out.update(self.faults.to_dict())
        out["observers"] = {
            w: {joint_key(j): s.to_dict() for j, s in enumerate(stats)}
            for w, stats in self.observers.items()
        }
        out["fault_outcomes"] = [o.to_dict() for o in self.outcomes]
        out["transient"] = {t.actuator: t.to_dict() for t in self.transients}
        out["wall_time"] = self.wall_time
        out["real_time_factor"] = self.real_time_factor
        return out


def window_mask(time: np.ndarray, window: Sequence[float]) -> np.ndarray:
    """Boolean mask of ``start <= time < end`` (NaN times excluded), (N,)."""
    start, end = window
    return (time >= start) & (time < end)


def window_stats(
    time: np.ndarray, error: np.ndarray, window: Sequence[float], name: str = "window"
) -> tuple[WindowStats, ...]:
    """Max, mean, std and RMSE of |error| per joint over `window`, in degrees.

    Args:
        time: Sample times (N,) [s].
        error: Tracking errors (N, n) [rad].
        window: [start, end) [s].
        name: Window name used in the error message.

    Raises:
        ConfigError: If the window holds no sample.
    """
    mask = window_mask(time, window)
    if not mask.any():
        span = (f"samples span [{np.nanmin(time):g}, {np.nanmax(time):g}] s"
                if np.isfinite(time).any() else "the run has no sample")
        raise ConfigError(
            f"metrics.{name} = [{window[0]}, {window[1]}] s holds no controller sample ({span})"
        )
    e = np.degrees(np.abs(error[mask]))  # (k, n)
    mean, std = e.mean(axis=0), e.std(axis=0)
    rmse = np.sqrt(np.mean(e**2, axis=0))
    return tuple(
        WindowStats(float(e[:, j].max()), float(mean[j]), float(std[j]), float(rmse[j]), len(e))
        for j in range(e.shape[1])
    )


def fault_onsets(
    config: Mapping[str, Any], actuator_names: Sequence[str], leakage: bool = True
) -> tuple:
    """Earliest onset per actuator of its faults of a leakage type (or of the other types) [s].

    None for an actuator without such a fault. A fault names its actuator in its ``actuator``
    field; other targets (a joint's sensor, a whole supply) concern no single actuator here.

    Raises:
        ConfigError: If a fault names an actuator not in `actuator_names`.
    """
    onsets: list[float | None] = [None] * len(actuator_names)
    for fault in parse_faults(config["faults"]):
        name = fault.parameters.get("actuator")
        if not name or fault_types.get(fault.type).leakage != leakage:
            continue
        if name not in actuator_names:
            raise fault.fail("actuator", f"one of {', '.join(actuator_names)}")
        i = list(actuator_names).index(name)
        earlier = onsets[i]
        onsets[i] = fault.onset if earlier is None else min(earlier, fault.onset)
    return tuple(onsets)


def detect(
    actuator: str, time: np.ndarray, switch: np.ndarray, onset: float | None,
    other_onset: float | None = None, end: float = math.inf,
) -> Detection:
    """Detection figures of one channel (rules in the module docstring).

    Args:
        actuator: Actuator name.
        time: Record times (R,) [s].
        switch: Switch signal of this channel (R,) [0/1].
        onset: Onset of its leakage fault [s], None without one.
        other_onset: Onset of its earliest fault of another type [s], None without one.
        end: End of the run [s] (``simulation.duration``): a fault from `end` on is not reached.
    """
    valid = np.isfinite(time) & np.isfinite(switch)
    time, on = time[valid], switch[valid] >= SWITCH_ON
    if on.size == 0 or on[0]:
        return Detection(actuator, onset, None, None, False, "not_applicable")
    if not on.any():
        status = "quiet" if onset is None else ("not_reached" if onset >= end else "missed")
        return Detection(actuator, onset, None, None, False, status)
    t = float(time[np.argmax(on)])
    if (onset is None or t < onset) and other_onset is not None and t >= other_onset:
        return Detection(actuator, onset, t, None, False, "misdiagnosis")
    if onset is None or t < onset:
        return Detection(actuator, onset, t, None, True, "false_alarm")
    return Detection(actuator, onset, t, t - onset, False, "detected")


def identify(
    actuator: str,
    time: np.ndarray,
    estimate: np.ndarray,
    true: np.ndarray,
    switch: np.ndarray,
    window: Sequence[float],
) -> Identification | None:
    """Identification error of one channel over `window` (rules in the module docstring).

    Args:
        actuator: Actuator name.
        time: Record times (R,) [s].
        estimate: C_hat (R,) [m^3/(s sqrt(Pa))].
        true: C_t (R,) [m^3/(s sqrt(Pa))].
        switch: Switch signal (R,) [0/1].
        window: [start, end) [s].
    """
    mask = window_mask(time, window)
    if not mask.any() or np.any(~(switch[mask] >= SWITCH_ON)):
        return None
    c_hat, c_t = estimate[mask], true[mask]
    absolute = float(np.mean(np.abs(c_hat - c_t)))
    mean_true = float(np.mean(c_t))
    if mean_true <= 0.0:
        return Identification(actuator, absolute, None, None)
    return Identification(
        actuator, absolute, absolute / mean_true, (float(np.mean(c_hat)) - mean_true) / mean_true
    )


def transient_peak(
    actuator: str, time: np.ndarray, error: np.ndarray, onset: float, span: float
) -> TransientPeak:
    """Peak |e| per joint [deg] over [onset, onset + span) of the controller samples.

    Args:
        actuator: Faulty actuator name.
        time: Controller sample times (N,) [s].
        error: Tracking errors (N, n) [rad].
        onset: Fault onset [s].
        span: Transient window length [s].
    """
    mask = window_mask(time, (onset, onset + span))
    if not mask.any():
        return TransientPeak(actuator, onset, (None,) * error.shape[1])
    peaks = np.degrees(np.abs(error[mask])).max(axis=0)  # (n,)
    return TransientPeak(actuator, onset, tuple(float(p) for p in peaks))


def fault_figures(
    trace: Trace, config: Mapping[str, Any], actuator_names: Sequence[str]
) -> FaultFigures:
    """Detection, identification and transient figures of every actuator."""
    onsets = fault_onsets(config, actuator_names)
    others = fault_onsets(config, actuator_names, leakage=False)
    metrics = config["metrics"]
    end = config.get("simulation", {}).get("duration", math.inf)  # [s] end of the run
    detection, identification, transient = [], [], []
    for i, (name, onset) in enumerate(zip(actuator_names, onsets, strict=True)):
        switch = trace.switch[:, i]
        detection.append(detect(name, trace.time, switch, onset, others[i], end))
        identification.append(identify(
            name, trace.time, trace.leakage_estimate[:, i], trace.leakage_true[:, i], switch,
            metrics["faulty_window"],
        ))
        if onset is not None:
            transient.append(transient_peak(
                name, trace.error_time, trace.error, onset, metrics["transient_window"]
            ))
    return FaultFigures(tuple(detection), tuple(identification), tuple(transient))


def _rms(values: np.ndarray) -> float | None:
    """RMS over rows, None if any value is NaN (no estimate)."""
    if values.size == 0 or np.isnan(values).any():
        return None
    return float(np.sqrt(np.mean(values**2)))


def observer_stats(trace: Trace, window: Sequence[float]) -> tuple[ObserverStats, ...]:
    """RMS of x4, x5 and of their estimation errors per joint over the record rows in window.

    x5 is per valve: with one valve per joint its figures are the joint's; where joints have
    several valves (n_v > n) they are None here (the record keeps x5 per valve).
    """
    rows = window_mask(trace.time, window)
    x4, x5 = trace.mismatched_true[rows], trace.matched_true[rows]
    e4 = trace.mismatched_estimate[rows] - x4
    e5 = trace.matched_estimate[rows] - x5
    per_joint = x5.shape[1] == x4.shape[1]
    return tuple(
        ObserverStats(_rms(x4[:, j]) or 0.0, _rms(e4[:, j]),
                      (_rms(x5[:, j]) or 0.0) if per_joint else None,
                      _rms(e5[:, j]) if per_joint else None)
        for j in range(trace.error.shape[1])
    )


def run_metrics(
    trace: Trace,
    config: Mapping[str, Any],
    actuator_names: Sequence[str],
    wall_time: float | None = None,
    real_time_factor: float | None = None,
) -> RunMetrics:
    """All metrics of one run.

    Args:
        trace: The recorded signals.
        config: The resolved configuration the run used (``[metrics]`` and ``[[faults]]``).
        actuator_names: Actuator names in the robot's order (the trace's column order).
        wall_time: Wall-clock time of the simulation [s], stored as is.
        real_time_factor: Simulated seconds per wall-clock second [-], stored as is.

    Raises:
        ConfigError: If a window holds no sample or a fault names an unknown actuator.
    """
    if len(actuator_names) != trace.switch.shape[1]:
        raise ConfigError(
            f"{len(actuator_names)} actuator names given for a trace of "
            f"{trace.switch.shape[1]} valves"
        )
    m = config["metrics"]
    healthy = window_stats(trace.error_time, trace.error, m["healthy_window"], "healthy_window")
    return RunMetrics(
        healthy=healthy,
        faulty=window_stats(trace.error_time, trace.error, m["faulty_window"], "faulty_window"),
        faults=fault_figures(trace, config, actuator_names),
        observers={w: observer_stats(trace, m[f"{w}_window"]) for w in WINDOWS},
        outcomes=fault_outcomes(trace, config, actuator_names),
        wall_time=wall_time,
        real_time_factor=real_time_factor,
        transients=transient_responses(
            trace.error_time, trace.error, fault_onsets(config, actuator_names), actuator_names,
            m["transient_window"], [s.max for s in healthy],
        ),
    )


# --- what the detector made of each fault ----------------------------------------------------

#: Verdicts of `fault_outcome`, in the order of the report's confusion table.
VERDICTS = ("detected", "misisolated", "missed", "misdiagnosis", "no_alarm", "not_reached",
            "false_alarm", "quiet")


@dataclass(frozen=True)
class FaultOutcome:
    """What the leakage detector made of one fault, and how much it cost in tracking.

    Attributes:
        label: "faults[k] type target".
        type: Fault type name.
        target: What it acts on.
        onset: Onset [s].
        alarms: Actuator name -> its first alarm time at or after the onset [s].
        peaks: max |e| per joint over [onset, onset + transient window) [deg] (None: no sample).
        verdict: One of `VERDICTS` (rules in the module docstring).
    """

    label: str
    type: str
    target: str
    onset: float
    alarms: Mapping[str, float]
    peaks: tuple[float | None, ...]
    verdict: str

    def to_dict(self) -> dict[str, Any]:
        """JSON layout."""
        return {
            "label": self.label, "type": self.type, "target": self.target, "onset": self.onset,
            "alarms": dict(self.alarms), "verdict": self.verdict,
            "peak": {joint_key(j): p for j, p in enumerate(self.peaks)},
        }


def first_alarms(
    time: np.ndarray, switch: np.ndarray, onset: float, actuator_names: Sequence[str]
) -> dict[str, float]:
    """Actuator -> first record time at or after `onset` when its switch sets, if clear before.

    Args:
        time: Record times (R,) [s].
        switch: Switch signals (R, n) [0/1].
        onset: Onset [s].
        actuator_names: Column names of `switch`.
    """
    alarms = {}
    before = time < onset
    for i, name in enumerate(actuator_names):
        on = switch[:, i] >= SWITCH_ON
        if before.any() and on[before][-1]:
            continue  # already set (an earlier fault, a false alarm, an always-on channel)
        after = on & ~before
        if after.any():
            alarms[name] = float(time[np.argmax(after)])
    return alarms


def fault_outcome(
    fault: Fault, trace: Trace, actuator_names: Sequence[str], span: float, end: float
) -> FaultOutcome:
    """The outcome of one fault (rules in the module docstring); `end`: end of the run [s]."""
    n = trace.error.shape[1]
    if fault.onset >= end:
        return FaultOutcome(fault.label, fault.type, fault.target, fault.onset, {},
                            (None,) * n, "not_reached")
    alarms = first_alarms(trace.time, trace.switch, fault.onset, actuator_names)
    peaks = transient_peak(fault.target, trace.error_time, trace.error, fault.onset, span).peaks
    if fault.magnitude == 0.0 and fault.parameters.get("mode") != "stuck":  # no fault at all
        verdict = "false_alarm" if alarms else "quiet"
    elif fault_types.get(fault.type).leakage:
        own = fault.parameters.get("actuator") in alarms
        verdict = "detected" if own else "misisolated" if alarms else "missed"
    else:
        verdict = "misdiagnosis" if alarms else "no_alarm"
    return FaultOutcome(fault.label, fault.type, fault.target, fault.onset, alarms, peaks,
                        verdict)


def fault_outcomes(
    trace: Trace, config: Mapping[str, Any], actuator_names: Sequence[str]
) -> tuple[FaultOutcome, ...]:
    """The outcome of every ``faults[k]`` of the run, in config order."""
    span = config["metrics"]["transient_window"]
    end = config.get("simulation", {}).get("duration")
    if end is None:  # a config without [simulation]: the last controller sample
        end = float(np.nanmax(trace.error_time)) if trace.error_time.size else -math.inf
    return tuple(fault_outcome(f, trace, actuator_names, span, end)
                 for f in parse_faults(config["faults"]))
