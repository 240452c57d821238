"""Reference joint trajectories: a sum of sinusoids plus a piecewise quintic, per joint.

One compiled type covers every kind of reference (the loop and the laws keep one compiled
signature): q_d(t) = offset + sum_j amplitude_j sin(omega_j t + phase_j) + p(t), where p is a
piecewise polynomial of degree 5 on shared breakpoints, held constant (at its end value, with
zero rate and acceleration) before the first breakpoint and after the last one. A sinusoid has
one term per joint and no polynomial; a multisine has several terms; waypoints and tables are
polynomials (`hydftc.scenario.trajectories`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import compiled, per_sample, per_sample_inline
from hydftc.core.deprecation import renamed_attributes

#: Coefficients of each polynomial segment: degree 5 (quintic), so q_d, its rate and its
#: acceleration are continuous wherever the segments join to that order.
POLYNOMIAL_COEFFICIENTS = 6


class Reference(NamedTuple):
    """q_d(t) = offset + sum_j amplitude_j sin(omega_j t + phase_j) + p(t), per joint.

    Attributes:
        offset: Mean position (n,) [rad] (prismatic: [m]).
        amplitude: Sinusoid amplitudes (n, m) [rad]; a joint with fewer terms has zeros.
        omega: Angular frequencies (n, m) [rad/s].
        phase: Phases (n, m) [rad].
        breaks: Polynomial breakpoints (k + 1,) [s], increasing; fewer than 2: no polynomial.
        coefficients: (k, 6, n): segment s, power d of (t - breaks[s]) [rad/s^d], joint i.
    """

    offset: np.ndarray
    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray
    breaks: np.ndarray
    coefficients: np.ndarray


def sinusoid(offset: np.ndarray, amplitude: np.ndarray, omega: np.ndarray,
             phase: np.ndarray) -> Reference:
    """q_d = offset + amplitude sin(omega t + phase) per joint (each (n,)), no polynomial.

    Args:
        offset: Mean position (n,) [rad].
        amplitude: Amplitude (n,) [rad].
        omega: Angular frequency (n,) [rad/s].
        phase: Phase (n,) [rad].
    """
    offset = np.asarray(offset, dtype=float)
    amplitude, omega, phase = (np.asarray(v, dtype=float).reshape(-1, 1)
                               for v in (amplitude, omega, phase))
    return Reference(offset, amplitude, omega, phase, np.zeros(0),
                     np.zeros((0, POLYNOMIAL_COEFFICIENTS, offset.size)))


def piecewise(breaks: np.ndarray, coefficients: np.ndarray) -> Reference:
    """A reference that is the piecewise quintic alone (no offset, no sinusoid).

    Args:
        breaks: Breakpoints (k + 1,) [s], increasing.
        coefficients: (k, 6, n), ascending powers of (t - breaks[s]).
    """
    n = coefficients.shape[2]
    empty = np.zeros((n, 0))
    return Reference(np.zeros(n), empty, empty.copy(), empty.copy(),
                     np.ascontiguousarray(breaks, dtype=float),
                     np.ascontiguousarray(coefficients, dtype=float))


@per_sample_inline
def segment_at(ref: Reference, t: float) -> int:
    """The segment holding t [s] (bisection); -1 before the first breakpoint, k after the last."""
    last = ref.breaks.shape[0] - 1
    if t < ref.breaks[0]:
        return -1
    if t >= ref.breaks[last]:
        return last
    low, high = 0, last
    while high - low > 1:
        mid = (low + high) // 2
        if t >= ref.breaks[mid]:
            low = mid
        else:
            high = mid
    return low


@per_sample_inline
def clamped_time(ref: Reference, t: float) -> tuple[int, float, float]:
    """(segment, local time tau [s], derivative factor): the held ends give tau at a bound, 0."""
    s = segment_at(ref, t)
    if s < 0:
        return 0, 0.0, 0.0
    last = ref.breaks.shape[0] - 1
    if s == last:
        return last - 1, ref.breaks[last] - ref.breaks[last - 1], 0.0
    return s, t - ref.breaks[s], 1.0


@per_sample
def reference_at(
    ref: Reference, t: float, qd: np.ndarray, qd_dot: np.ndarray, qd_ddot: np.ndarray
) -> None:
    """Write q_d [rad], its rate [rad/s] and acceleration [rad/s^2] at t [s] into the outputs.

    q_d is computed exactly as by `reference_position`. The polynomial's derivatives come
    from one Horner pass (p, p' and p''/2 of synthetic division).
    """
    for i in range(ref.offset.shape[0]):
        position, rate, acceleration = ref.offset[i], 0.0, 0.0
        for j in range(ref.amplitude.shape[1]):
            angle = ref.omega[i, j] * t + ref.phase[i, j]
            s = np.sin(angle)
            c = np.cos(angle)
            position = position + ref.amplitude[i, j] * s
            rate = rate + ref.amplitude[i, j] * ref.omega[i, j] * c
            acceleration = acceleration - ref.amplitude[i, j] * ref.omega[i, j] ** 2 * s
        qd[i], qd_dot[i], qd_ddot[i] = position, rate, acceleration
    if ref.breaks.shape[0] < 2:
        return
    segment, tau, factor = clamped_time(ref, t)
    for i in range(ref.offset.shape[0]):
        p, d1, d2 = 0.0, 0.0, 0.0
        for d in range(POLYNOMIAL_COEFFICIENTS - 1, -1, -1):
            d2 = d2 * tau + d1
            d1 = d1 * tau + p
            p = p * tau + ref.coefficients[segment, d, i]
        qd[i] = qd[i] + p
        qd_dot[i] = qd_dot[i] + factor * d1
        qd_ddot[i] = qd_ddot[i] + factor * 2.0 * d2


@per_sample_inline
def reference_position(ref: Reference, t: float, qd: np.ndarray) -> None:
    """Write q_d at t [s] into qd (n,) [rad]: `reference_at`'s q_d to the bit."""
    for i in range(ref.offset.shape[0]):
        position = ref.offset[i]
        for j in range(ref.amplitude.shape[1]):
            position = position + ref.amplitude[i, j] * np.sin(ref.omega[i, j] * t
                                                                + ref.phase[i, j])
        qd[i] = position
    if ref.breaks.shape[0] < 2:
        return
    segment, tau, _ = clamped_time(ref, t)
    for i in range(ref.offset.shape[0]):
        p = 0.0
        for d in range(POLYNOMIAL_COEFFICIENTS - 1, -1, -1):
            p = p * tau + ref.coefficients[segment, d, i]
        qd[i] = qd[i] + p


@compiled
def reference_samples(ref: Reference, t: np.ndarray, qd: np.ndarray, qd_dot: np.ndarray,
                      qd_ddot: np.ndarray) -> None:
    """`reference_at` at every time of t (k,) [s] into rows of qd, qd_dot, qd_ddot (k, n)."""
    for k in range(t.shape[0]):
        reference_at(ref, t[k], qd[k], qd_dot[k], qd_ddot[k])


def sampled(ref: Reference, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q_d, rate, acceleration) at the times t (k,) [s], each (k, n) [rad, rad/s, rad/s^2]."""
    t = np.ascontiguousarray(t, dtype=float)
    qd, qd_dot, qd_ddot = (np.zeros((t.size, ref.offset.size)) for _ in range(3))
    reference_samples(ref, t, qd, qd_dot, qd_ddot)
    return qd, qd_dot, qd_ddot


def end_time(ref: Reference) -> float:
    """The last breakpoint [s] (0 without a polynomial): after it the polynomial is held."""
    return float(ref.breaks[-1]) if ref.breaks.size >= 2 else 0.0


def repeat_time(ref: Reference) -> float:
    """A time [s] after which q_d repeats what came before or stays constant (inf: unknown).

    A polynomial alone is constant after its end; a sinusoid of one term per joint repeats
    after its longest period; a sum of several sinusoids of one joint may never repeat.
    """
    moving = ref.amplitude != 0.0  # (n, m)
    if ref.breaks.size >= 2:
        return end_time(ref) if not moving.any() else math.inf
    if (moving.sum(axis=1) > 1).any():
        return math.inf
    periods = 2.0 * np.pi / np.abs(ref.omega[moving])
    return float(periods.max()) if periods.size else 0.0


# Deprecated in 0.2.0: a sinusoid is one kind of `Reference`, built by `sinusoid`.
__getattr__ = renamed_attributes(
    __name__, {"SinusoidReference": "hydftc.scenario.reference:sinusoid"})
