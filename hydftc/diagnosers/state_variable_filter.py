"""Causal state-variable filter: a signal and its first derivatives through one low-pass.

Parity and parameter-estimation diagnosis needs the derivatives of measured signals (pressure
rates, joint velocities and accelerations). The state-variable filter (Isermann's
"Model-based fault detection and diagnosis - status and applications", Annual Reviews in
Control 2005; D. Yu, Control Eng. Practice 5(9), 1997) passes the signal y through

    H(s) = w^m / (s + w)^m

and reads y_f = H y, y_f' = s H y, ..., y_f^(k) = s^k H y (k < m) from the same filter, so every
signal and derivative a residual combines carries the same delay. Each s^k H is discretised
exactly for a command held over the sample (zero-order hold) and run causally (`lfilter` with
its state): the filter can run sample by sample in a closed loop, which a zero-phase filter
cannot. It starts at rest at the first sample's value (no start-up transient for a constant
signal).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import signal

from hydftc.core.errors import ConfigError

#: Relative spread of the sample period the filter accepts [-] (records are uniform to rounding).
PERIOD_TOLERANCE = 1e-6


class StateVariableFilter(NamedTuple):
    """The discretised filters s^k H(s), k = 0 .. order - 1 (build with `make_filter`).

    Attributes:
        bandwidth: w [rad/s].
        order: m, the order of H; derivatives up to m - 1 [-].
        period: Sample period [s].
        numerators: b of each s^k H, k = 0 .. m - 1.
        denominator: a, shared.
    """

    bandwidth: float
    order: int
    period: float
    numerators: tuple[np.ndarray, ...]
    denominator: np.ndarray


def make_filter(bandwidth: float, order: int, period: float) -> StateVariableFilter:
    """The state-variable filter of `order` at `bandwidth` [rad/s] for samples every `period` [s].

    Raises:
        ConfigError: On a non-positive bandwidth or period, an order below 2, or a bandwidth
            at or above the Nyquist frequency pi / period.
    """
    if not (np.isfinite(bandwidth) and bandwidth > 0.0 and np.isfinite(period) and period > 0.0):
        raise ConfigError(f"state-variable filter: bandwidth {bandwidth!r} rad/s and period "
                          f"{period!r} s must be positive")
    if order < 2:
        raise ConfigError(f"state-variable filter: order {order!r} must be >= 2")
    if bandwidth >= np.pi / period:
        raise ConfigError(f"state-variable filter: bandwidth {bandwidth:g} rad/s is not below "
                          f"the Nyquist frequency {np.pi / period:g} rad/s")
    den = np.poly(np.full(order, -bandwidth))  # (s + w)^m
    nums = []
    for k in range(order):
        num = np.zeros(k + 1)
        num[0] = bandwidth**order  # w^m s^k
        b, a, _ = signal.cont2discrete((num, den), period, method="zoh")
        nums.append(np.atleast_1d(np.squeeze(b)))
        denominator = np.asarray(a, dtype=float)
    return StateVariableFilter(float(bandwidth), int(order), float(period), tuple(nums),
                               denominator)


def sample_period(time: np.ndarray) -> float:
    """The uniform sample period of `time` [s].

    Raises:
        ConfigError: If the samples are not uniform within PERIOD_TOLERANCE.
    """
    steps = np.diff(time)
    period = float(np.median(steps))
    if np.max(np.abs(steps - period)) > PERIOD_TOLERANCE * period + 1e-12:
        raise ConfigError(f"measurements.time: samples are not uniform (period {period:g} s, "
                          f"steps from {steps.min():g} to {steps.max():g} s)")
    return period


def derivatives(filt: StateVariableFilter, y: np.ndarray, count: int) -> list[np.ndarray]:
    """[H y, s H y, ..., s^(count-1) H y] along axis 0 of y (N, ...), causal.

    Args:
        filt: The filter.
        y: Samples every filt.period, time along axis 0 (N, ...).
        count: How many outputs, 1 .. filt.order.

    Raises:
        ConfigError: If count is out of range.
    """
    if not 1 <= count <= filt.order:
        raise ConfigError(f"state-variable filter: {count} outputs asked; allowed 1 .. "
                          f"{filt.order} (its order)")
    y = np.asarray(y, dtype=float)
    out = []
    for b in filt.numerators[:count]:
        b = np.concatenate([np.zeros(len(filt.denominator) - len(b)), b])
        zi = signal.lfilter_zi(b, filt.denominator)  # steady state for a unit step
        shape = (-1,) + (1,) * (y.ndim - 1)
        state = zi.reshape(shape) * y[:1]
        values, _ = signal.lfilter(b, filt.denominator, y, axis=0, zi=state)
        out.append(values)
    return out
