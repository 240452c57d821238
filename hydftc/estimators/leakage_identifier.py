"""Online identifier of the internal-leakage coefficient (eqs. 22-24), per actuator.

Model (22): ``z = b - f3 C_t + f`` with ``z`` the measured force rate (Levant differentiator of
x3) [N/s], ``b = f1 u - f2`` the nominal force rate [N/s] and ``f3`` the leakage regressor
[N/s per m^3/(s sqrt(Pa))] = [N sqrt(Pa) / m^3]. Prediction (23): ``z_hat = b - f3 C_hat``.
Adaptive law (24): ``dC_hat/dt = -Gamma f3 (z - z_hat)``, i.e. per channel::

    dC_hat/dt = -a C_hat - Gamma f3 (z - b),    a = Gamma f3^2 [1/s]

Units: C_hat [m^3/(s sqrt(Pa))], so Gamma [m^6 / (N^2 Pa s)] (= [(m^3/(s sqrt(Pa)))^2 s / N^2]);
then Gamma f3^2 is a rate [1/s]. With the paper's Gamma = 1e-28 and f3 ~ 1e14 along the reference
trajectory, Gamma f3^2 ~ 1 1/s: the estimate settles in about a second.

Discretization: exact for f3, z, b held over the period T (the law is linear in C_hat)::

    C_hat <- exp(-a T) C_hat - T phi(a T) Gamma f3 (z - b),   phi(x) = (1 - exp(-x)) / x

``phi`` is evaluated with ``expm1`` and by its series near 0 (phi(0) = 1), so f3 -> 0 needs no
division: the estimate simply holds (no excitation, no information). The result is then
projected onto ``[c_min, c_max]``; for a scalar parameter, clipping after an exact step is the
discrete form of the projection operator.

Projection default ``[0, inf)``: in eq. (7) C_f multiplies ``sqrt|dP| sgn(dP)``, a flow from the
high- to the low-pressure chamber; a negative coefficient would be a flow against the pressure
difference (an energy source), which no leakage path produces. Clipping at 0 also keeps the
compensation ``s f3 C_hat`` in the control law (32) from adding a non-physical force rate while
the estimate is still transient.

Per-channel ``active`` flags: the proposed controller runs (24) for a channel only once its fault
is detected (Remark 3; s_i = 1); BCA keeps all channels active. An inactive channel holds its
estimate.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import per_sample
from hydftc.core.errors import ConfigError
from hydftc.estimators.validation import bounded_scalar, positive_vector

# Below this a T the series 1 - x/2 + x^2/6 of phi(x) = (1 - e^-x)/x is exact to double precision.
_PHI_SERIES_LIMIT = 1e-5


class IdentifierParams(NamedTuple):
    """Leakage identifier over m actuators (built by `make_identifier`).

    Attributes:
        gamma: Adaptation gain Gamma per channel, (m,) [m^6 / (N^2 Pa s)].
        period: Sample period T [s].
        c_min: Lower projection bound per channel, (m,) [m^3/(s sqrt(Pa))].
        c_max: Upper projection bound per channel, (m,) [m^3/(s sqrt(Pa))].
    """

    gamma: np.ndarray  # (m,)
    period: float
    c_min: np.ndarray  # (m,)
    c_max: np.ndarray  # (m,)


def make_identifier(gamma, period, c_min=0.0, c_max=math.inf) -> IdentifierParams:
    """Build and validate the leakage identifier.

    Args:
        gamma: Gamma, scalar or (m,) positive [m^6 / (N^2 Pa s)] (paper: 1e-28).
        period: Sample period T [s].
        c_min: Lower projection bound, scalar or (m,) [m^3/(s sqrt(Pa))] (default 0).
        c_max: Upper projection bound, scalar or (m,), may be inf [m^3/(s sqrt(Pa))].

    Returns:
        The validated parameters.

    Raises:
        ConfigError: On a non-positive gain or period, a bad shape or c_min > c_max.
    """
    g = positive_vector("gamma", gamma, "m^6/(N^2 Pa s)")
    t = bounded_scalar("period", period, "s")
    m = g.shape[0]
    bounds = []
    for name, value in (("c_min", c_min), ("c_max", c_max)):
        try:
            arr = np.broadcast_to(np.asarray(value, dtype=np.float64), (m,)).copy()
        except ValueError:
            raise ConfigError(
                f"{name} has shape {np.shape(value)}; expected a scalar or ({m},)"
            ) from None
        if np.any(np.isnan(arr)):
            raise ConfigError(f"{name} = {value!r} [m^3/(s sqrt(Pa))] contains NaN")
        bounds.append(arr)
    lo, hi = bounds
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        i = int(bad[0])
        raise ConfigError(
            f"c_min[{i}] = {float(lo[i])!r} > c_max[{i}] = {float(hi[i])!r} [m^3/(s sqrt(Pa))]; "
            "need c_min <= c_max"
        )
    return IdentifierParams(gamma=g, period=t, c_min=lo, c_max=hi)


def identifier_state(params: IdentifierParams, c0=0.0) -> np.ndarray:
    """Initial estimate, projected onto the bounds, (m,) [m^3/(s sqrt(Pa))].

    Args:
        params: Identifier parameters.
        c0: Initial estimate, scalar or (m,) [m^3/(s sqrt(Pa))].

    Returns:
        The estimate array (m,).
    """
    m = params.gamma.shape[0]
    c = np.broadcast_to(np.asarray(c0, dtype=np.float64), (m,)).copy()
    return np.clip(c, params.c_min, params.c_max)


@per_sample
def identifier_step(params, c_hat, f3, z, b, active):
    """Advance the leakage estimate by one period with held inputs, in place.

    Args:
        params: `IdentifierParams`.
        c_hat: Estimate (m,) [m^3/(s sqrt(Pa))], updated in place.
        f3: Leakage regressor (m,) [N sqrt(Pa) / m^3].
        z: Measured force rate (m,) [N/s].
        b: Nominal force rate ``f1 u - f2`` (m,) [N/s].
        active: (m,) flags (non-zero = adapt, zero = hold).

    Raises:
        ConfigError: If an input does not have the m channels of params.
    """
    m = params.gamma.shape[0]
    if (
        c_hat.shape[0] != m
        or f3.shape[0] != m
        or z.shape[0] != m
        or b.shape[0] != m
        or (active.shape[0] != m)
    ):
        raise ConfigError("identifier_step: an input does not have the params' channel count")
    t = params.period
    for i in range(m):
        if active[i] == 0:
            continue
        gi = params.gamma[i]
        x = gi * f3[i] * f3[i] * t  # a T [-]
        if x < _PHI_SERIES_LIMIT:
            phi = 1.0 - 0.5 * x + x * x / 6.0
        else:
            phi = -math.expm1(-x) / x
        decay = math.exp(-x)
        c = decay * c_hat[i] - t * phi * gi * f3[i] * (z[i] - b[i])
        if c < params.c_min[i]:
            c = params.c_min[i]
        elif c > params.c_max[i]:
            c = params.c_max[i]
        c_hat[i] = c


__all__ = ["IdentifierParams", "identifier_state", "identifier_step", "make_identifier"]
