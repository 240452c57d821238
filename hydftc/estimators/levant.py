"""Levant's arbitrary-order robust exact differentiator, sampled, for m decoupled channels.

Continuous-time form (recursive form of Levant 2003, eq. (11)), order k, per channel::

    z0' = v0,  v0 = -l_k L^(1/(k+1)) |z0 - f|^(k/(k+1)) sign(z0 - f) + z1
    zj' = vj,  vj = -l_(k-j) L^(1/(k-j+1)) |zj - v(j-1)|^((k-j)/(k-j+1)) sign(zj - v(j-1)) + z(j+1)
    zk' = -l_0 L sign(zk - v(k-1))

with ``L >= sup |f^(k+1)|`` (the Lipschitz constant of the k-th derivative). Then z_j -> f^(j) in
finite time. Gains: ``l_0..l_5 = 1.1, 1.5, 3, 5, 8, 12`` (Levant 2003, Sec. 6), i.e. k=1: (1.5, 1.1)
and k=2: (3, 1.5, 1.1) for (z0, z1[, z2]).

Reference: A. Levant, "Higher-order sliding modes, differentiation and output-feedback control",
Int. J. Control 76(9/10):924-941, 2003. Discretization with Taylor terms: M. Livne and A. Levant,
"Proper discretization of homogeneous differentiators", Automatica 50(8):2007-2014, 2014.

Discretization: the measured input f is sampled every ``dt`` and held over the sample; the state
is advanced by ``substeps`` explicit steps of length h = dt / substeps. With ``taylor=True``
(default) each step also adds the Taylor terms of the chain,
``zj += h vj + sum_{s=2}^{k-j} h^s / s! z(j+s)`` (Livne & Levant 2014); without them it is the
plain explicit Euler step. For k = 1 the two coincide.

Accuracy (Levant 2003, Th. 5-7): after a finite-time transient, with sampling period ``dt`` and
no noise, ``|z_j - f^(j)| <= mu_j L dt^(k+1-j)``; so the first derivative is O(L dt) for k = 1 and
O(L dt^2) for k = 2. With measurement noise bounded by eps the error is
``<= nu_j L^(j/(k+1)) eps^((k+1-j)/(k+1))`` (the best achievable asymptotics). The constants
mu_j, nu_j depend on the gains and the discretization (tests bound mu_1 by 4 for k = 1
and by 6 for k = 2).
Measured at T = 0.2 ms (one-step-ahead estimate vs the true derivative, after convergence):
on sin(2 pi t), k = 1 reaches 2.9 L T and k = 2 with Taylor terms 3.4 L T^2, plain Euler for
k = 2 is ~90x worse (its error is O(T), not O(T^2)). Substeps with the input held over the
sample make things worse (the differentiator then differentiates the staircase): keep
``substeps = 1`` unless the input is interpolated. A signal whose (k+1)-th derivative exceeds L
(e.g. a step in the rate of a force) makes the estimate leave the bound for a short transient
(about 5 ms for a 400 N/s rate step with k = 2, L = 1e8 N/s^3) rather than destroying it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.core.errors import ConfigError
from hydftc.estimators.validation import positive_vector

# Levant (2003), Sec. 6: recursive-form gains lambda_0 .. lambda_5, valid for orders k <= 5.
LEVANT_2003_GAINS = (1.1, 1.5, 3.0, 5.0, 8.0, 12.0)
MAX_ORDER = len(LEVANT_2003_GAINS) - 1
TWO_THIRDS = 2.0 / 3.0  # exponent (k - j) / (k - j + 1) of z0 for k = 2, as make_levant has it


class LevantParams(NamedTuple):
    """Parameters of an order-k Levant differentiator over m channels (built by `make_levant`).

    Attributes:
        order: Differentiation order k (the state holds f, f', ..., f^(k)).
        lipschitz: Bound L on |f^(k+1)| per channel, (m,) [unit of f / s^(k+1)].
        gains: Recursive-form gains for z0..zk, (k+1,) [-] (z0's gain first).
        scaled_gains: ``gains[j] * L^(1/(k-j+1))`` per channel, (k+1, m).
        exponents: Exponent of |sigma_j| in the correction of z_j, ``(k-j)/(k-j+1)``, (k+1,) [-].
        substeps: Explicit steps per sample (input held over the sample) [-].
        taylor: 1 to add the Taylor terms of Livne & Levant (2014), 0 for plain Euler [-].
    """

    order: int
    lipschitz: np.ndarray  # (m,)
    gains: np.ndarray  # (k+1,)
    scaled_gains: np.ndarray  # (k+1, m)
    exponents: np.ndarray  # (k+1,)
    substeps: int
    taylor: int


def make_levant(
    order: int,
    lipschitz,
    substeps: int = 1,
    gains=None,
    taylor: bool = True,
) -> LevantParams:
    """Build and validate the parameters of a Levant differentiator.

    Args:
        order: Differentiation order k, 1 <= k <= 5 (k = 2 gives f' with error O(L dt^2)).
        lipschitz: Bound L on |f^(k+1)|, scalar or (m,) [unit of f / s^(k+1)].
        substeps: Explicit steps per sample, >= 1 [-].
        gains: Recursive-form gains for z0..zk, (k+1,) positive [-]; default Levant (2003).
        taylor: Add the Taylor terms of Livne & Levant (2014) to each step (default True).

    Returns:
        The validated parameters.

    Raises:
        ConfigError: On an order, Lipschitz constant, substep count or gain out of range.
    """
    if (
        isinstance(order, bool)
        or not isinstance(order, int | np.integer)
        or not (1 <= order <= MAX_ORDER)
    ):
        raise ConfigError(f"order = {order!r} [-] out of range; allowed integers 1..{MAX_ORDER}")
    order = int(order)
    lip = positive_vector("lipschitz", lipschitz, "unit of f / s^(k+1)")
    if isinstance(substeps, bool) or not isinstance(substeps, int | np.integer) or substeps < 1:
        raise ConfigError(f"substeps = {substeps!r} [-] out of range; allowed integers >= 1")
    if gains is None:
        g = np.array(LEVANT_2003_GAINS[: order + 1][::-1], dtype=np.float64)
    else:
        g = np.asarray(gains, dtype=np.float64)
        if g.shape != (order + 1,):
            raise ConfigError(
                f"gains has shape {g.shape}; expected ({order + 1},) for order {order}"
            )
        g = positive_vector("gains", g, "-")
    j = np.arange(order + 1)
    exponents = (order - j) / (order - j + 1.0)
    scaled = g[:, None] * lip[None, :] ** (1.0 / (order - j + 1.0))[:, None]
    return LevantParams(
        order=order,
        lipschitz=lip,
        gains=g,
        scaled_gains=np.ascontiguousarray(scaled),
        exponents=exponents,
        substeps=int(substeps),
        taylor=1 if taylor else 0,
    )


def levant_state(params: LevantParams, f0) -> np.ndarray:
    """Initial state: z0 = f0, higher derivatives zero.

    Args:
        params: Differentiator parameters.
        f0: Initial measurement, scalar or (m,).

    Returns:
        State array (k+1, m): row j estimates f^(j).
    """
    m = params.lipschitz.shape[0]
    f0 = np.broadcast_to(np.asarray(f0, dtype=np.float64), (m,))
    state = np.zeros((params.order + 1, m))
    state[0] = f0
    return state


@per_sample_inline
def root_power(x: float, p: float) -> float:
    """The power x ** p for x >= 0: square and cube roots for the exponents 1/2 and 2/3 (k <= 2).

    Within 16 ulps (2e-15 relative) of pow's value, at a fraction of its cost (pow was a quarter
    of the closed loop's time, docs/assumptions.md A96); other exponents (k >= 3) use pow.
    """
    if p == 0.5:
        return np.sqrt(x)
    if p == TWO_THIRDS:
        root = np.cbrt(x)
        return root * root
    return x**p


@per_sample
def levant_step(params, state, f, dt):
    """Advance the differentiator over one sample of length dt, in place.

    Args:
        params: `LevantParams`.
        state: (k+1, m) state, updated in place; row 1 estimates f', row 2 f'' (k >= 2).
        f: Measurement at the start of the sample, held over it, (m,).
        dt: Sample period [s].

    Raises:
        ConfigError: If state or f do not match the params' shapes.
    """
    k = params.order
    g = params.scaled_gains
    p = params.exponents
    n_sub = params.substeps
    h = dt / n_sub
    m = params.lipschitz.shape[0]
    if state.shape[0] != k + 1 or state.shape[1] != m or f.shape[0] != m:
        raise ConfigError("levant_step: state / f do not match the params' (order + 1, m)")
    for _ in range(n_sub):
        for i in range(m):
            v_prev = f[i]
            for j in range(k + 1):
                sigma = state[j, i] - v_prev
                if j < k:
                    v = -g[j, i] * root_power(abs(sigma), p[j]) * np.sign(sigma) + state[j + 1, i]
                else:
                    v = -g[j, i] * np.sign(sigma)
                # Taylor terms use z(j+2).. which are still at their old values (ascending j).
                inc = h * v
                if params.taylor == 1:
                    hs = h
                    for s in range(2, k - j + 1):
                        hs = hs * h / s
                        inc += hs * state[j + s, i]
                state[j, i] += inc
                v_prev = v


def levant_accuracy_bound(params: LevantParams, dt: float, derivative: int = 1, mu=None):
    """Order-of-magnitude accuracy ``mu * L * dt^(k+1-j)`` of derivative j, (m,).

    Args:
        params: Differentiator parameters.
        dt: Sample period [s].
        derivative: Which derivative j (1 <= j <= k).
        mu: Constant; default 1 (the measured constants are of order 1, see module docstring).

    Returns:
        The bound per channel [unit of f / s^j].
    """
    if not 1 <= derivative <= params.order:
        raise ConfigError(
            f"derivative = {derivative!r} out of range; allowed 1..{params.order} for this order"
        )
    mu = 1.0 if mu is None else float(mu)
    return mu * params.lipschitz * dt ** (params.order + 1 - derivative)


__all__ = [
    "LEVANT_2003_GAINS",
    "LevantParams",
    "levant_accuracy_bound",
    "levant_state",
    "levant_step",
    "make_levant",
]
