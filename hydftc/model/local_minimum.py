"""The smallest value of a function near a few starting points, within bounds (Nelder-Mead).

A grid sees a narrow minimum only if a grid point falls in it; refining the worst grid points
by a local search finds the minimum between them (the load-time check of J_a's conditioning,
`hydftc.model.robot`: a crane's 12-points-per-joint grid saw an inverse condition number of
5.3e-3 where the pose between its points had 3.4e-7).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

#: Function evaluations of one local search per searched coordinate.
EVALUATIONS_PER_COORDINATE = 150
#: Step in the coordinates below which a search stops [the coordinates' unit, rad].
COORDINATE_TOLERANCE = 1e-7


class LocalMinimum(NamedTuple):
    """The smallest value found and where.

    Attributes:
        x: The point (d,).
        value: f(x).
    """

    x: np.ndarray
    value: float


def local_minimum(f: Callable[[np.ndarray], float], starts: np.ndarray, lower: np.ndarray,
                  upper: np.ndarray) -> LocalMinimum:
    """The least f over bounded Nelder-Mead searches from each row of starts (k, d).

    Args:
        f: The function of a point (d,); a NaN counts as the smallest value (a lost rank)
            and is returned as NaN.
        starts: Starting points (k, d), within the bounds.
        lower: Lower bounds (d,).
        upper: Upper bounds (d,).
    """
    from scipy.optimize import minimize  # here: `import hydftc.cli` stays free of scipy

    best = LocalMinimum(np.asarray(starts[0], dtype=float), float(f(starts[0])))
    bounds = list(zip(lower, upper, strict=True))
    for start in starts:
        found = minimize(lambda x: _finite(f(x)), start, method="Nelder-Mead", bounds=bounds,
                         options={"xatol": COORDINATE_TOLERANCE, "fatol": 0.0,
                                  "maxfev": EVALUATIONS_PER_COORDINATE * len(start)})
        if not found.fun < _finite(best.value):
            continue
        best = LocalMinimum(np.asarray(found.x, dtype=float), float(f(found.x)))
    return best


#: What a NaN counts as in the search (below any value of the functions searched here).
NAN_VALUE = -1e300


def _finite(value: float) -> float:
    return NAN_VALUE if np.isnan(value) else float(value)
