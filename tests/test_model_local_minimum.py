"""Bounded local searches from the worst grid points (`hydftc.model.local_minimum`)."""

import numpy as np
import pytest

from hydftc.model.local_minimum import local_minimum

LOWER, UPPER = np.array([-1.0, -1.0]), np.array([1.0, 1.0])


def _narrow_well(x):
    # The inverse condition number of [[1, 1], [1, 1 + d]] row-normalised, d = 50 (x0 - 0.1234):
    # zero on the line x0 = 0.1234, which a 12-point grid over [-1, 1] misses.
    d = 50.0 * (x[0] - 0.1234) + 0.0 * x[1]
    rows = np.array([[1.0, 1.0], [1.0, 1.0 + d]])
    rows /= np.linalg.norm(rows, axis=1, keepdims=True)
    s = np.linalg.svd(rows, compute_uv=False)
    return s[-1] / s[0]


def test_a_narrow_minimum_between_grid_points_is_found():
    axis = np.linspace(-1.0, 1.0, 12)
    grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), -1).reshape(-1, 2)
    values = np.array([_narrow_well(x) for x in grid])
    assert values.min() > 5e-2  # what the grid sees
    found = local_minimum(_narrow_well, grid[np.argsort(values)[:4]], LOWER, UPPER)
    assert found.value < 1e-5
    assert found.x[0] == pytest.approx(0.1234, abs=1e-6)
    assert found.value == pytest.approx(_narrow_well(found.x), rel=1e-12)


def test_the_search_stays_within_the_bounds():
    found = local_minimum(lambda x: float(x[0] + x[1]), np.array([[0.5, 0.5]]), LOWER, UPPER)
    np.testing.assert_allclose(found.x, LOWER, atol=1e-6)
    assert found.value == pytest.approx(-2.0, abs=1e-6)


def test_a_nan_counts_as_the_smallest_value():
    found = local_minimum(lambda x: np.nan if x[0] < -0.5 else 1.0 + x[0],
                          np.array([[0.0, 0.0]]), LOWER, UPPER)
    assert np.isnan(found.value) and found.x[0] < -0.5
