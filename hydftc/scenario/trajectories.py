"""Piecewise-quintic references through joint samples: minimum-jerk segments, quintic splines.

Both give a `Reference` whose polynomial holds q_d(t) (offset zero, no sinusoid), continuous in
position, rate and acceleration (what the backstepping law's alpha1_dot needs), and at rest at
both ends, so the constant extension beyond the last sample is continuous to the same order
(docs/assumptions.md A140).

* `minimum_jerk`: one quintic per interval, at rest at every sample (Flash and Hogan 1985):
  q = q0 + (q1 - q0)(10 s^3 - 15 s^4 + 6 s^5), s = (t - t0) / (t1 - t0). Continuous to q''.
* `quintic_spline`: the interpolating spline of degree 5 through every sample (scipy's
  `make_interp_spline`), at rest at both ends: continuous to q'''' inside, the samples are
  passed through without stopping.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.scenario.reference import POLYNOMIAL_COEFFICIENTS, Reference, piecewise

#: Interpolations of joint samples, by config name.
INTERPOLATIONS = ("spline", "minimum_jerk")


def check_samples(times: np.ndarray, positions: np.ndarray, what: str) -> None:
    """Times (k,) [s] finite and strictly increasing, positions (k, n) finite, k >= 2.

    Args:
        times: Sample times (k,) [s].
        positions: Joint positions (k, n) [rad].
        what: How a sample is named in messages, with ``{k}`` for its index
            (``reference.waypoints[{k}]``, ``row {k}``).

    Raises:
        ConfigError: Naming the first offending sample and what is allowed.
    """
    if times.size < 2:
        raise ConfigError(f"{what.format(k=0)}: {times.size} sample(s); a reference needs at "
                          "least 2 (the first and the last time)")
    for k in range(times.size):
        if not math.isfinite(times[k]) or not np.all(np.isfinite(positions[k])):
            raise ConfigError(f"{what.format(k=k)}: time or position is not a finite number")
        if k and times[k] <= times[k - 1]:
            raise ConfigError(
                f"{what.format(k=k)}: time {times[k]:.9g} s is not after the previous "
                f"sample's {times[k - 1]:.9g} s; times must increase strictly")


def minimum_jerk(times: np.ndarray, positions: np.ndarray) -> Reference:
    """Minimum-jerk quintic segments through the samples, at rest at each one.

    Args:
        times: Sample times (k,) [s], strictly increasing.
        positions: Joint positions (k, n) [rad].
    """
    duration = np.diff(times)[:, None]  # (k - 1, 1) [s]
    step = np.diff(positions, axis=0)  # (k - 1, n) [rad]
    c = np.zeros((times.size - 1, POLYNOMIAL_COEFFICIENTS, positions.shape[1]))
    c[:, 0] = positions[:-1]
    c[:, 3] = 10.0 * step / duration**3
    c[:, 4] = -15.0 * step / duration**4
    c[:, 5] = 6.0 * step / duration**5
    return piecewise(times, c)


def quintic_spline(times: np.ndarray, positions: np.ndarray) -> Reference:
    """The interpolating quintic spline through the samples, at rest at both ends.

    Args:
        times: Sample times (k,) [s], strictly increasing.
        positions: Joint positions (k, n) [rad].
    """
    from scipy.interpolate import make_interp_spline  # here: `import hydftc.cli` stays light

    rest = [(1, np.zeros(positions.shape[1])), (2, np.zeros(positions.shape[1]))]
    spline = make_interp_spline(times, positions, k=5, bc_type=(rest, rest))
    return piecewise(times, taylor_coefficients(spline, times))


def taylor_coefficients(spline: Any, breaks: np.ndarray) -> np.ndarray:
    """(k, 6, n) ascending Taylor coefficients of a quintic spline at each interval's start.

    The spline's knots are the breaks (odd degree), so on each interval the Taylor polynomial
    at its left end is the spline itself.
    """
    left = breaks[:-1]
    return np.stack([spline(left, nu=d) / math.factorial(d)
                     for d in range(POLYNOMIAL_COEFFICIENTS)], axis=1)


def interpolated(times: np.ndarray, positions: np.ndarray, interpolation: str,
                 what: str) -> Reference:
    """The samples checked (`check_samples`), then interpolated by `interpolation`'s name."""
    times = np.asarray(times, dtype=float)
    positions = np.asarray(positions, dtype=float)
    check_samples(times, positions, what)
    builder = {"spline": quintic_spline, "minimum_jerk": minimum_jerk}[interpolation]
    return builder(times, positions)
