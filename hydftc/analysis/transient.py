"""Transient response after each fault onset: peak, integral of |e| and settling time.

Per fault onset and joint, from the controller samples (``trace.error_time``, ``trace.error``):

* peak: max |e| [deg] over ``[onset, onset + metrics.transient_window)`` (the same number as
  `hydftc.analysis.metrics.transient_peak`);
* integral: the integral of |e| over that window [deg s], by the rectangle rule on the controller
  samples (each sample holds for one period, as the zero-order hold does);
* settling time [s]: how long after the onset |e| is back within ``SETTLING_FACTOR`` times the
  joint's healthy-window maximum for good: the end of the last sample over that bound, minus the
  onset, searched up to the horizon (the next fault onset on any actuator, or the end of the run).
  0 if |e| never leaves the bound; None ("not settled") if the horizon's last sample is still
  over it.

Everything here is a pure numpy function of the arrays and the resolved configuration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Settling bound, as a multiple of the healthy-window maximum |e| [-] (issue 11's definition).
SETTLING_FACTOR = 1.5


@dataclass(frozen=True)
class JointTransient:
    """Transient figures of one joint after one onset.

    Attributes:
        peak: max |e| over the transient window [deg], None if it holds no sample.
        integral: Integral of |e| over the transient window [deg s], None if no sample.
        settling_time: Time after the onset to settle within the bound [s], None if not settled.
        bound: SETTLING_FACTOR times the healthy maximum |e| [deg].
    """

    peak: float | None
    integral: float | None
    settling_time: float | None
    bound: float

    def to_dict(self) -> dict[str, float | None]:
        """{"peak" [deg], "integral" [deg s], "settling_time" [s], "bound" [deg]}."""
        return {"peak": self.peak, "integral": self.integral,
                "settling_time": self.settling_time, "bound": self.bound}


@dataclass(frozen=True)
class TransientResponse:
    """Transient figures of every joint after the fault onset of one actuator.

    Attributes:
        actuator: Faulty actuator name.
        onset: Its fault onset [s].
        joints: One entry per joint, (n,).
    """

    actuator: str
    onset: float
    joints: tuple[JointTransient, ...]

    def to_dict(self) -> dict:
        """{"onset": s, "joint1": {...}, ...} (see `JointTransient.to_dict`)."""
        return {"onset": self.onset,
                **{f"joint{j + 1}": t.to_dict() for j, t in enumerate(self.joints)}}


def settling_time(time: np.ndarray, magnitude: np.ndarray, onset: float, bound: float,
                  period: float) -> float | None:
    """Time after `onset` from which `magnitude` stays within `bound` [s] (rules above).

    Args:
        time: Sample times from the onset to the horizon (N,) [s].
        magnitude: |e| at those samples (N,) [deg].
        onset: Fault onset [s].
        bound: Settling bound [deg].
        period: Controller period [s] (a sample holds for one period).
    """
    over = np.flatnonzero(magnitude > bound)
    if over.size == 0:
        return 0.0
    if over[-1] == magnitude.size - 1:
        return None
    return float(time[over[-1]] + period - onset)


def joint_transients(
    time: np.ndarray, error: np.ndarray, onset: float, span: float, horizon: float,
    healthy_max: Sequence[float],
) -> tuple[JointTransient, ...]:
    """Transient figures per joint after one onset.

    Args:
        time: Controller sample times (N,) [s], uniformly spaced.
        error: Tracking errors (N, n) [rad].
        onset: Fault onset [s].
        span: Transient window length [s].
        horizon: End of the settling search [s] (next onset or end of run).
        healthy_max: Healthy-window max |e| per joint (n,) [deg].
    """
    period = float(time[1] - time[0]) if time.size > 1 else 0.0
    magnitude = np.degrees(np.abs(error))  # (N, n)
    window = (time >= onset) & (time < onset + span)
    after = (time >= onset) & (time < horizon)
    out = []
    for j in range(error.shape[1]):
        bound = SETTLING_FACTOR * float(healthy_max[j])
        if not window.any():
            out.append(JointTransient(None, None, None, bound))
            continue
        e = magnitude[window, j]
        settle = settling_time(time[after], magnitude[after, j], onset, bound, period)
        out.append(JointTransient(float(e.max()), float(e.sum() * period), settle, bound))
    return tuple(out)


def transient_responses(
    time: np.ndarray, error: np.ndarray, onsets: Sequence[float | None],
    actuator_names: Sequence[str], span: float, healthy_max: Sequence[float],
) -> tuple[TransientResponse, ...]:
    """One `TransientResponse` per faulty actuator, in actuator order.

    Args:
        time: Controller sample times (N,) [s].
        error: Tracking errors (N, n) [rad].
        onsets: Fault onset per actuator [s], None for a healthy one.
        actuator_names: Actuator names, in the same order.
        span: Transient window length [s].
        healthy_max: Healthy-window max |e| per joint (n,) [deg].
    """
    known = sorted(o for o in onsets if o is not None)
    end = float(time[-1]) + (float(time[1] - time[0]) if time.size > 1 else 0.0)
    out = []
    for name, onset in zip(actuator_names, onsets, strict=True):
        if onset is None:
            continue
        later = [o for o in known if o > onset]
        horizon = later[0] if later else end
        out.append(TransientResponse(
            name, onset, joint_transients(time, error, onset, span, horizon, healthy_max)
        ))
    return tuple(out)


__all__ = [
    "SETTLING_FACTOR",
    "JointTransient",
    "TransientResponse",
    "joint_transients",
    "settling_time",
    "transient_responses",
]
