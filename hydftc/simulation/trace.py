"""Preallocated time series of one run: what is recorded, at which rate."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Trace(NamedTuple):
    """Recorded signals of one run.

    Rows of the record arrays are samples every record period; `error` holds the tracking error
    at every controller sample (for the metrics).

    Attributes:
        time: Record times (R,) [s].
        position: Joint positions q (R, n) [rad].
        desired: Desired positions q_d (R, n) [rad].
        velocity: Joint velocities (R, n) [rad/s].
        pressure_cap: Chamber-1 pressures P1 (R, n) [Pa].
        pressure_rod: Chamber-2 pressures P2 (R, n) [Pa].
        command: Saturated valve voltages u (R, n) [V].
        mismatched_estimate: x4_hat (R, n) [rad/s^2].
        mismatched_true: x4 = qdd - M^-1 (J_a^T x3 - C v - G), nominal model (R, n) [rad/s^2].
        matched_estimate: x5_hat (R, n) [N/s].
        matched_true: x5 = dx3/dt - (f1 u - f2), nominal model (R, n) [N/s].
        leakage_estimate: C_t_hat (R, n) [m^3/(s sqrt(Pa))].
        leakage_true: C_t (R, n) [m^3/(s sqrt(Pa))].
        switch: Switching term s (R, n) [0/1].
        fault_value: Each fault's true value (R, F): faults[k]'s value on its first channel
            [that channel's unit, `hydftc.faults.channels`].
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
    error_time: np.ndarray
    error: np.ndarray


def allocate_trace(n: int, records: int, samples: int, faults: int = 0) -> Trace:
    """Arrays for `records` recorded rows and `samples` controller samples, NaN-filled."""
    row = {name: np.full((records, n), np.nan) for name in Trace._fields[1:14]}
    return Trace(
        time=np.full(records, np.nan),
        **row,
        fault_value=np.full((records, faults), np.nan),
        error_time=np.full(samples, np.nan),
        error=np.full((samples, n), np.nan),
    )


def truncate(trace: Trace, records: int, samples: int) -> Trace:
    """The first `records` rows and `samples` error samples (after an early stop)."""
    parts = [a[:records] for a in trace[:15]]
    return Trace(*parts, trace.error_time[:samples], trace.error[:samples])
