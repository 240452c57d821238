"""Preallocated time series of one run: what is recorded, at which rate."""

from __future__ import annotations

import os
from pathlib import Path
from typing import NamedTuple

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.diagnosers.alarms import ALARM_SIZE

#: Share of the available memory one run's trace may take [-]: the metrics copy the error
#: samples once more (|e| in degrees over a window) and a record is written from the arrays.
TRACE_MEMORY_SHARE = 0.5
#: Bytes per recorded value (float64).
VALUE_BYTES = 8


class Trace(NamedTuple):
    """Recorded signals of one run.

    Rows of the record arrays are samples every record period; `error` holds the tracking error
    at every controller sample (for the metrics).

    Attributes:
        time: Record times (R,) [s].
        position: Joint positions q (R, n) [rad].
        desired: Desired positions q_d (R, n) [rad].
        velocity: Joint velocities (R, n) [rad/s].
        pressure_cap: Chamber-1 pressures P1 (R, n_v) [Pa], one column per valve.
        pressure_rod: Chamber-2 pressures P2 (R, n_v) [Pa].
        command: Saturated valve voltages u (R, n_v) [V].
        mismatched_estimate: x4_hat (R, n) [rad/s^2].
        mismatched_true: x4 = qdd - M^-1 (J_a^T x3 - C v - G), nominal model (R, n) [rad/s^2].
        matched_estimate: x5_hat (R, n_v) [N/s].
        matched_true: x5 = dx3/dt - (f1 u - f2), nominal model (R, n_v) [N/s].
        leakage_estimate: C_t_hat (R, n_v) [m^3/(s sqrt(Pa))].
        leakage_true: C_t (R, n_v) [m^3/(s sqrt(Pa))].
        switch: Switching term s (R, n_v) [0/1].
        fault_value: Each fault's true value (R, F): faults[k]'s value on its first channel
            [that channel's unit, `hydftc.faults.channels`].
        measured_position: Joint positions as the controller measured them (R, n) [rad]: with
            the measurement noise and the sensor faults (`position` is the true state).
        measured_pressure_cap: P1 as measured (R, n_v) [Pa].
        measured_pressure_rod: P2 as measured (R, n_v) [Pa].
        measured_supply_pressure: Supply pressure at each valve's port as measured (R, n_v)
            [Pa]; NaN where the robot declares no supply-pressure sensor.
        contact_force: World-frame force (x, y, z) of each contact (R, 3 k) [N], from the
            recorded true state (`hydftc.plant.contacts`); no column without contact.
        alarm: The diagnoser's current alarm (R, A), A = `hydftc.diagnosers.alarms.ALARM_SIZE`
            columns `ALARM_FIELDS` (codes; NaN: no alarm).
        error_time: Controller sample times (N,) [s].
        error: Tracking error q - q_d at every controller sample (N, n) [rad].
    """

    time: np.ndarray
    position: np.ndarray
    desired: np.ndarray
    velocity: np.ndarray
    pressure_cap: np.ndarray
    pressure_rod: np.ndarray
    command: np.ndarray
    mismatched_estimate: np.ndarray
    mismatched_true: np.ndarray
    matched_estimate: np.ndarray
    matched_true: np.ndarray
    leakage_estimate: np.ndarray
    leakage_true: np.ndarray
    switch: np.ndarray
    fault_value: np.ndarray
    measured_position: np.ndarray
    measured_pressure_cap: np.ndarray
    measured_pressure_rod: np.ndarray
    measured_supply_pressure: np.ndarray
    contact_force: np.ndarray
    alarm: np.ndarray
    error_time: np.ndarray
    error: np.ndarray


#: The record signals with one column per joint; the others have one per valve.
JOINT_SIGNALS = ("position", "desired", "velocity", "mismatched_estimate", "mismatched_true")
#: What the controller saw, recorded beside the true state (the diagnosers' input).
MEASURED_SIGNALS = ("measured_position", "measured_pressure_cap", "measured_pressure_rod",
                    "measured_supply_pressure")


def allocate_trace(
    n: int, records: int, samples: int, faults: int = 0, valves: int | None = None,
    contacts: int = 0,
) -> Trace:
    """Arrays for `records` recorded rows and `samples` controller samples, NaN-filled.

    n joints, `valves` valves (None: n) and `contacts` contacts: the columns of each signal
    (`JOINT_SIGNALS`).
    """
    n_v = n if valves is None else valves
    row = {name: np.full((records, n if name in JOINT_SIGNALS else n_v), np.nan)
           for name in Trace._fields[1:14]}
    return Trace(
        time=np.full(records, np.nan),
        **row,
        fault_value=np.full((records, faults), np.nan),
        measured_position=np.full((records, n), np.nan),
        measured_pressure_cap=np.full((records, n_v), np.nan),
        measured_pressure_rod=np.full((records, n_v), np.nan),
        measured_supply_pressure=np.full((records, n_v), np.nan),
        contact_force=np.full((records, 3 * contacts), np.nan),
        alarm=np.full((records, ALARM_SIZE), np.nan),
        error_time=np.full(samples, np.nan),
        error=np.full((samples, n), np.nan),
    )


def truncate(trace: Trace, records: int, samples: int) -> Trace:
    """The first `records` rows and `samples` error samples (after an early stop)."""
    parts = [a[:records] for a in trace[:-2]]
    return Trace._make([*parts, trace.error_time[:samples], trace.error[:samples]])


def trace_bytes(
    n: int, records: int, samples: int, valves: int | None = None, contacts: int = 0
) -> tuple[int, int]:
    """Memory of `allocate_trace`'s arrays [bytes]: (record rows, controller samples)."""
    n_v = n if valves is None else valves
    signals = len(Trace._fields[1:14])
    measured_valve = len(MEASURED_SIGNALS) - 1  # P1, P2 and Ps per valve; q per joint
    per_row = (1 + n * (len(JOINT_SIGNALS) + 1)
               + n_v * (signals - len(JOINT_SIGNALS) + measured_valve) + 3 * contacts
               + ALARM_SIZE)
    per_sample = 1 + n  # error_time + error
    return VALUE_BYTES * records * per_row, VALUE_BYTES * samples * per_sample


def available_memory() -> int | None:
    """MemAvailable of /proc/meminfo [bytes] (Linux), else free physical pages, else None."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, AttributeError):
        return None


def check_trace_memory(
    n: int, records: int, samples: int, available: int | None, valves: int | None = None,
    contacts: int = 0,
) -> None:
    """Refuse a trace larger than `TRACE_MEMORY_SHARE` of the available memory.

    Args:
        n: Number of joints.
        records: Record rows.
        samples: Controller samples.
        available: Available memory [bytes] (None: unknown, no check).
        valves: Number of valves (None: n).
        contacts: Number of contacts.

    Raises:
        ConfigError: With the estimate, the memory available and the settings to change.
    """
    rows, errors = trace_bytes(n, records, samples, valves, contacts)
    if available is None or rows + errors <= TRACE_MEMORY_SHARE * available:
        return
    raise ConfigError(
        f"simulation.duration: the trace would take {(rows + errors) / 1e9:.3g} GB ({records} "
        f"record rows: {rows / 1e9:.3g} GB, {samples} controller samples: {errors / 1e9:.3g} GB), "
        f"more than {TRACE_MEMORY_SHARE:g} of the available memory ({available / 1e9:.3g} GB); "
        "shorten simulation.duration or raise simulation.record_period"
    )
