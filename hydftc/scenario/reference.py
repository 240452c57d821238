"""Reference joint trajectories: offset plus sinusoid per joint."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import per_sample, per_sample_inline


class SinusoidReference(NamedTuple):
    """q_d(t) = offset + amplitude sin(omega t + phase), per joint (shape (n,) each).

    Attributes:
        offset: Mean position [rad].
        amplitude: Amplitude [rad].
        omega: Angular frequency [rad/s].
        phase: Phase [rad].
    """

    offset: np.ndarray
    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray


@per_sample
def reference_at(
    ref: SinusoidReference, t: float, qd: np.ndarray, qd_dot: np.ndarray, qd_ddot: np.ndarray
) -> None:
    """Write q_d [rad], its rate [rad/s] and acceleration [rad/s^2] at t [s] into the outputs.

    q_d is computed exactly as by `reference_position`.
    """
    for i in range(ref.offset.shape[0]):
        angle = ref.omega[i] * t + ref.phase[i]
        s = np.sin(angle)
        c = np.cos(angle)
        qd[i] = ref.offset[i] + ref.amplitude[i] * s
        qd_dot[i] = ref.amplitude[i] * ref.omega[i] * c
        qd_ddot[i] = -ref.amplitude[i] * ref.omega[i] ** 2 * s


@per_sample_inline
def reference_position(ref: SinusoidReference, t: float, qd: np.ndarray) -> None:
    """Write q_d at t [s] into qd (n,) [rad]: `reference_at`'s q_d to the bit, one sine each."""
    for i in range(ref.offset.shape[0]):
        qd[i] = ref.offset[i] + ref.amplitude[i] * np.sin(ref.omega[i] * t + ref.phase[i])
