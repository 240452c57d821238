"""Diagnosis of recorded runs: the measurements a run's controller saw, and diagnosers on them.

`measurements_of` turns a run's `Trace` into the diagnosers' input: the *measured* channels
(`measured_position`, `measured_pressure_cap`, `measured_pressure_rod` and, where the robot
declares a supply-pressure sensor, `measured_supply_pressure`: with the sensor noise and the
sensor faults the controller saw), the applied commands, the record times and the
controller's detector flags. The true state (`position`, `pressure_cap`, ...) and the true fault
values are never read.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.diagnosers import Alarm, Measurements, registry
from hydftc.model.robot import Robot
from hydftc.simulation.trace import Trace

#: The Trace fields a diagnoser's input is made of (and nothing else).
MEASURED_FIELDS = ("time", "measured_position", "measured_pressure_cap",
                   "measured_pressure_rod", "measured_supply_pressure", "command", "switch")


def measurements_of(trace: Trace, start: float = 0.0) -> Measurements:
    """The measured channels of a recorded run from `start` [s] on.

    Raises:
        ConfigError: If the trace has no measured channels (a record written before they were
            recorded: all NaN).
    """
    values = {name: np.asarray(getattr(trace, name)) for name in MEASURED_FIELDS}
    keep = np.isfinite(values["time"]) & (values["time"] >= start)
    if not keep.any() or np.isnan(values["measured_position"][keep]).all():
        raise ConfigError("trace: no measured channels recorded (measured_position is NaN); "
                          "re-run the scenario with this hydftc to record them")
    switch = values["switch"][keep]
    supply = values["measured_supply_pressure"][keep]
    return Measurements(
        time=values["time"][keep], q=values["measured_position"][keep],
        p1=values["measured_pressure_cap"][keep], p2=values["measured_pressure_rod"][keep],
        u=values["command"][keep],
        # every valve's port measured (a supply sensor on each valve's supply), else none
        supply_pressure=supply if supply.size and np.isfinite(supply).all() else None,
        switch=None if np.isnan(switch).all() else np.nan_to_num(switch),
    )


def diagnose_trace(
    trace: Trace, robot: Robot, diagnoser: str = "residual_bank", **params: Any
) -> tuple[Alarm, ...]:
    """Run the registered `diagnoser` with `params` on a recorded run's measurements."""
    return registry.make(diagnoser, robot, **params).diagnose(measurements_of(trace))


class Truth(NamedTuple):
    """What a scored run's fault was (for the evaluation only; a diagnoser never sees it).

    Attributes:
        fault_type: Fault type name, or "none" for a healthy run.
        location: Its location as an `Alarm` names it.
        mode: Sensor-fault mode, else "".
        onset: Onset [s] (inf for a healthy run).
    """

    fault_type: str
    location: str
    mode: str
    onset: float


class Score(NamedTuple):
    """A diagnoser's alarms on one run against its fault.

    Attributes:
        truth: The run's fault.
        false_alarms: Alarms before the onset (all of a healthy run's).
        detection_delay: First alarm at or after the onset, less the onset [s] (NaN: none).
        isolation_delay: First alarm naming a type, less the onset [s] (NaN: none).
        diagnosed: "type location (mode)" of that first isolating alarm, "unknown" if every
            alarm after the onset was unknown, "none" if there was none.
        correct: Whether it names the true type and location.
        magnitude: Its estimated magnitude [type unit].
        true_magnitude: The fault's true value over the window the estimate rests on (its
            mean) [type unit] (NaN if not comparable).
        final: "type location (mode)" of the last alarm ("none" without alarms).
    """

    truth: Truth
    false_alarms: int
    detection_delay: float
    isolation_delay: float
    diagnosed: str
    correct: bool
    magnitude: float
    true_magnitude: float
    final: str = "none"


def fault_truth(entry: Mapping[str, Any] | None) -> Truth:
    """The `Truth` of one `[[faults]]` entry (None: healthy), locations named as alarms do."""
    if not entry:
        return Truth("none", "", "", math.inf)
    kind = entry["type"]
    if kind == "external_leakage" or kind == "pressure_sensor":
        location = f"{entry['actuator']} {entry.get('chamber', 'cap')}"
    elif kind == "supply_pressure_drop":
        location = f"supply {entry['supply']}" if entry.get("supply") else entry["actuator"]
    elif kind == "position_sensor":
        location = entry["joint"]
    else:
        location = entry["actuator"]
    mode = entry.get("mode", "bias") if kind.endswith("_sensor") else ""
    return Truth(kind, location, mode, float(entry.get("onset", 0.0)))


def true_magnitude(truth: Truth, trace: Trace, time: float, window: float = 0.0) -> float:
    """The fault's mean value over [time - window, time] in its type's unit (first fault)."""
    if truth.fault_type == "none" or trace.fault_value.shape[1] == 0 or truth.mode in (
            "stuck", "noise"):
        return math.nan
    last = min(int(np.searchsorted(trace.time, time)), trace.time.size - 1)
    first = min(int(np.searchsorted(trace.time, time - window)), last)
    value = float(np.mean(trace.fault_value[first:last + 1, 0]))
    return 1.0 - value if truth.fault_type == "valve_gain_loss" else value


def _label(alarm: Alarm) -> str:
    mode = f" ({alarm.mode})" if alarm.mode else ""
    return f"{alarm.fault_type} {alarm.location}{mode}".strip()


def score(alarms: Sequence[Alarm], truth: Truth, trace: Trace, window: float = 0.0) -> Score:
    """The alarms of one run scored against its fault (window: the diagnoser's [s])."""
    before = [a for a in alarms if a.time < truth.onset]
    after = [a for a in alarms if a.time >= truth.onset]
    isolating = [a for a in after if a.isolated]
    nan = math.nan
    final = _label(alarms[-1]) if alarms else "none"
    if not after:
        return Score(truth, len(before), nan, nan, "none", False, nan, nan, final)
    detected = after[0].time - truth.onset
    if not isolating:
        return Score(truth, len(before), detected, nan, "unknown", False, nan, nan, final)
    first = isolating[0]
    correct = (first.fault_type, first.location) == (truth.fault_type, truth.location)
    return Score(truth, len(before), detected, first.time - truth.onset, _label(first),
                 correct, first.magnitude, true_magnitude(truth, trace, first.time, window),
                 final)
