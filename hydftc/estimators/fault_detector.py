"""Threshold fault detector (eq. 26), latched, with a start-up window and a persistence time.

Eq. (26): ``s_i = 1 if |x5_hat_i| >= rho_i else 0``. Three additions, each a parameter:

* Latching: once set, s_i stays 1. The paper speaks of faults being "detected" and switches the
  controller structure on s_i (Remark 3); unlatched, s_i would chatter, because ``|x5| ~ f3 C_t``
  scales with ``sqrt|P1 - P2|`` and dips below any threshold at every force reversal.
* Start-up window: samples with ``t < ignore_until`` are ignored (the observers are settling from
  their initial state and x5_hat has a large transient).
* Persistence: the condition must hold on consecutive samples for at least ``hold_time`` before
  the flag sets (default 0: the first sample over the threshold sets it).

The detection time (NaN until detected) is the time of the sample at which the flag set.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import per_sample
from hydftc.core.errors import ConfigError
from hydftc.estimators.validation import bounded_scalar, positive_vector

# Relative tolerance (fraction of a period) when comparing accumulated time with hold_time.
_TIME_TOLERANCE = 1e-6


class DetectorParams(NamedTuple):
    """Fault detector over m actuators (built by `make_detector`).

    Attributes:
        threshold: rho per channel, (m,) [N/s].
        ignore_until: End of the start-up window [s].
        hold_time: Time the condition must hold before detection [s].
        period: Sample period T [s].
    """

    threshold: np.ndarray  # (m,)
    ignore_until: float
    hold_time: float
    period: float


class DetectorState(NamedTuple):
    """Mutable arrays of the detector (from `detector_state`).

    Attributes:
        flags: s_i as float64 0/1, (m,).
        detection_time: Time the flag set, NaN until then, (m,) [s].
        time_over_threshold: Duration of the current run over the threshold, NaN while below,
            (m,) [s].
    """

    flags: np.ndarray  # (m,)
    detection_time: np.ndarray  # (m,)
    time_over_threshold: np.ndarray  # (m,)


def make_detector(
    threshold, period, ignore_until=0.0, hold_time=0.0, channels=None
) -> DetectorParams:
    """Build and validate the fault detector.

    Args:
        threshold: rho, scalar or (m,) positive [N/s].
        period: Sample period T [s].
        ignore_until: End of the start-up window [s] (default 0).
        hold_time: Persistence time [s] (default 0).
        channels: Number of channels m to broadcast a scalar threshold to (default: its size).

    Returns:
        The validated parameters.

    Raises:
        ConfigError: On a non-positive threshold or period, a negative time, or a bad shape.
    """
    if channels is not None:
        if isinstance(channels, bool) or not isinstance(channels, int | np.integer) or channels < 1:
            raise ConfigError(f"channels = {channels!r} out of range; allowed integers >= 1")
        if np.ndim(threshold) == 0:
            threshold = np.full(int(channels), float(threshold))
    rho = positive_vector("threshold", threshold, "N/s")
    t = bounded_scalar("period", period, "s")
    return DetectorParams(
        threshold=rho,
        ignore_until=bounded_scalar("ignore_until", ignore_until, "s", allow_zero=True),
        hold_time=bounded_scalar("hold_time", hold_time, "s", allow_zero=True),
        period=t,
    )


def detector_state(m: int) -> DetectorState:
    """Fresh detector state for m channels: no detection.

    Args:
        m: Number of channels.

    Returns:
        The state arrays.
    """
    if isinstance(m, bool) or not isinstance(m, int | np.integer) or m < 1:
        raise ConfigError(f"m = {m!r} channels out of range; allowed integers >= 1")
    return DetectorState(
        flags=np.zeros(m),
        detection_time=np.full(m, np.nan),
        time_over_threshold=np.full(m, np.nan),
    )


@per_sample
def detector_step(params, state, x5_hat, t):
    """Update the detection flags with the matched-disturbance estimate at time t, in place.

    Args:
        params: `DetectorParams`.
        state: `DetectorState`, updated in place.
        x5_hat: Matched-disturbance estimate (m,) [N/s].
        t: Time of the sample [s].

    Raises:
        ConfigError: If x5_hat or state do not have the m channels of params.
    """
    m = params.threshold.shape[0]
    if x5_hat.shape[0] != m or state.flags.shape[0] != m:
        raise ConfigError("detector_step: x5_hat / state do not have the params' channel count")
    tol = _TIME_TOLERANCE * params.period
    for i in range(x5_hat.shape[0]):
        if state.flags[i] != 0.0:
            continue  # latched
        if t < params.ignore_until or not abs(x5_hat[i]) >= params.threshold[i]:
            state.time_over_threshold[i] = np.nan
            continue
        if np.isnan(state.time_over_threshold[i]):
            state.time_over_threshold[i] = 0.0
        else:
            state.time_over_threshold[i] += params.period
        if state.time_over_threshold[i] >= params.hold_time - tol:
            state.flags[i] = 1.0
            state.detection_time[i] = t


__all__ = ["DetectorParams", "DetectorState", "detector_state", "detector_step", "make_detector"]
