"""Linear extended-state observers (eqs. 19 and 21), discretized exactly for held inputs.

One generic observer for a chain of r integrators whose last state is the extended (lumped
disturbance) state, per channel::

    xi = [y, y', ..., y^(r-2), d]                       # (r,)
    d/dt xi_j     = xi_(j+1)                 j < r-2
    d/dt xi_(r-2) = b_known + xi_(r-1)
    d/dt xi_(r-1) = h                        (unknown, bounded: Assumption 5)
    y = xi_0

Observer: ``xi_hat' = (A - L C) xi_hat + B b_known + L y`` with ``L_j = binom(r, j+1) w^(j+1)``,
so that the error dynamics ``A - L C`` have the characteristic polynomial ``(s + w)^r`` (r = 3:
L = [3w, 3w^2, w^3], eq. (19); r = 2: L = [2w, w^2], eq. (21)).

Discretization: exact for zero-order-hold inputs (``b_known`` and ``y`` held over the sample of
length T): with ``M = [[A - L C, B, L], [0, 0, 0]]`` (size r+2), ``expm(M T) = [[Ad, Bd], [0, I]]``
and ``xi_hat <- Ad xi_hat + Bd [b_known, y]``. The discrete error dynamics have the eigenvalue
``exp(-w T)`` of multiplicity r, whatever w T (no stability limit, unlike Euler at w T > 2/r).
The step maps the estimate at ``t_k`` to ``t_k + T`` using the inputs measured at ``t_k``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import allocating, per_sample
from hydftc.core.errors import ConfigError
from hydftc.estimators.validation import bounded_scalar, positive_vector


class EsoParams(NamedTuple):
    """Discrete extended-state observer over m channels (built by `make_eso`).

    Attributes:
        Ad: State transition of the observer over one period, (m, r, r) [-].
        Bd: Input matrix for the held inputs ``[b_known, y]``, (m, r, 2).
        bandwidth: Observer bandwidth w per channel, (m,) [1/s].
        period: Sample period T [s].
    """

    Ad: np.ndarray  # (m, r, r)
    Bd: np.ndarray  # (m, r, 2)
    bandwidth: np.ndarray  # (m,)
    period: float


def observer_gain(order: int, bandwidth: float) -> np.ndarray:
    """Gain ``L_j = binom(r, j+1) w^(j+1)`` placing all error poles at -w, (r,).

    Args:
        order: Chain length r (>= 2).
        bandwidth: Bandwidth w [1/s].

    Returns:
        The gain vector (r,) [1/s^(j+1)].
    """
    return np.array([math.comb(order, j + 1) * bandwidth ** (j + 1) for j in range(order)])


def continuous_matrices(order: int, bandwidth: float):
    """Continuous observer matrices ``(A - L C, B, L)`` of one channel.

    Args:
        order: Chain length r (>= 2).
        bandwidth: Bandwidth w [1/s].

    Returns:
        ``(F, B, L)`` with F (r, r), B (r,) the known-input column and L (r,) the output gain.
    """
    a = np.diag(np.ones(order - 1), k=1)
    gain = observer_gain(order, bandwidth)
    a[:, 0] -= gain
    b = np.zeros(order)
    b[order - 2] = 1.0
    return a, b, gain


def make_eso(order: int, bandwidth, period) -> EsoParams:
    """Build an extended-state observer of chain length r, discretized exactly (ZOH).

    Args:
        order: Chain length r >= 2 (states y, ..., y^(r-2), d).
        bandwidth: Bandwidth w, scalar or (m,) [1/s]; all error poles at -w.
        period: Sample period T [s].

    Returns:
        The discrete observer parameters.

    Raises:
        ConfigError: On an order < 2, non-positive bandwidth or period, or a bad shape.
    """
    import scipy.linalg  # lazy: half a second of import, for the commands that build observers

    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 2:
        raise ConfigError(f"order = {order!r} [-] out of range; allowed integers >= 2")
    order = int(order)
    w = positive_vector("bandwidth", bandwidth, "1/s")
    t = bounded_scalar("period", period, "s")
    m = w.shape[0]
    ad = np.empty((m, order, order))
    bd = np.empty((m, order, 2))
    aug = np.zeros((order + 2, order + 2))
    for i in range(m):
        f, b, gain = continuous_matrices(order, float(w[i]))
        aug[:order, :order] = f
        aug[:order, order] = b
        aug[:order, order + 1] = gain
        e = scipy.linalg.expm(aug * t)
        ad[i] = e[:order, :order]
        bd[i] = e[:order, order:]
    return EsoParams(Ad=ad, Bd=bd, bandwidth=w, period=t)


def make_mismatched_observer(bandwidth, period) -> EsoParams:
    """Mismatched disturbance observer (19): states ``(x1, x2, x4)`` per joint.

    x1 is the joint angle [rad] (the output), x2 the joint velocity [rad/s] and
    ``x4 = -M^-1 d`` the lumped mismatched disturbance [rad/s^2]. The known input ``b_known`` is
    the nominal acceleration ``M^-1 (J_a^T x3 - C x2_bar - G)`` [rad/s^2], computed by the
    controller. Gain ``[3w, 3w^2, w^3]`` with ``w = omega_e1``.

    Args:
        bandwidth: omega_e1, scalar or (n,) [1/s].
        period: Controller sample period T [s].

    Returns:
        An r = 3 `EsoParams`.
    """
    return make_eso(3, bandwidth, period)


def make_matched_observer(bandwidth, period) -> EsoParams:
    """Matched disturbance observer (21): states ``(x3, x5)`` per actuator.

    x3 = A1 P1 - A2 P2 is the actuator force [N] (the output) and ``x5 = f - f3 C_t`` the
    lumped matched disturbance [N/s]. The known input ``b_known`` is the nominal force rate
    ``f1 u - f2(x1, x2_bar)`` [N/s], computed by the controller. Gain ``[2w, w^2]`` with
    ``w = omega_e2``.

    Args:
        bandwidth: omega_e2, scalar or (n,) [1/s].
        period: Controller sample period T [s].

    Returns:
        An r = 2 `EsoParams`.
    """
    return make_eso(2, bandwidth, period)


def eso_state(params: EsoParams, y0) -> np.ndarray:
    """Initial observer state: output y0, derivatives and disturbance zero.

    Args:
        params: Observer parameters.
        y0: Initial output, scalar or (m,).

    Returns:
        State array (m, r).
    """
    m, r = params.Ad.shape[0], params.Ad.shape[1]
    state = np.zeros((m, r))
    state[:, 0] = np.broadcast_to(np.asarray(y0, dtype=np.float64), (m,))
    return state


@per_sample
def eso_step(params, state, b_known, y):
    """Advance the observer by one period with held inputs, in place.

    Args:
        params: `EsoParams`.
        state: (m, r) estimate at t_k, replaced by the estimate at t_k + T.
        b_known: Known input of the last integrator held over the sample, (m,).
        y: Measured output at t_k, held over the sample, (m,).

    Raises:
        ConfigError: If state or inputs do not match the params' shapes.
    """
    ad = params.Ad
    bd = params.Bd
    m = ad.shape[0]
    r = ad.shape[1]
    if state.shape[0] != m or state.shape[1] != r or b_known.shape[0] != m or y.shape[0] != m:
        raise ConfigError("eso_step: state / inputs do not match the params' (m, r)")
    for i in range(m):
        if r == 2:
            s0 = state[i, 0]
            s1 = state[i, 1]
            state[i, 0] = (
                ad[i, 0, 0] * s0
                + ad[i, 0, 1] * s1
                + bd[i, 0, 0] * b_known[i]
                + (bd[i, 0, 1] * y[i])
            )
            state[i, 1] = (
                ad[i, 1, 0] * s0
                + ad[i, 1, 1] * s1
                + bd[i, 1, 0] * b_known[i]
                + (bd[i, 1, 1] * y[i])
            )
        elif r == 3:
            s0 = state[i, 0]
            s1 = state[i, 1]
            s2 = state[i, 2]
            for j in range(3):
                state[i, j] = (
                    ad[i, j, 0] * s0
                    + ad[i, j, 1] * s1
                    + ad[i, j, 2] * s2
                    + bd[i, j, 0] * b_known[i]
                    + bd[i, j, 1] * y[i]
                )
        else:  # general chain length (not used by the paper's observers)
            _general_eso_row(ad, bd, state, b_known, y, i)


# _nrt=True: allocates one small temporary; callers compiled without reference counting
# (`_nrt=False`) would otherwise pass that setting down to this kernel.
@allocating
def _general_eso_row(ad, bd, state, b_known, y, i):
    """Row i of `eso_step` for any chain length r."""
    r = ad.shape[1]
    old = state[i].copy()
    for j in range(r):
        acc = bd[i, j, 0] * b_known[i] + bd[i, j, 1] * y[i]
        for c in range(r):
            acc += ad[i, j, c] * old[c]
        state[i, j] = acc


__all__ = [
    "EsoParams",
    "continuous_matrices",
    "eso_state",
    "eso_step",
    "make_eso",
    "make_matched_observer",
    "make_mismatched_observer",
    "observer_gain",
]
