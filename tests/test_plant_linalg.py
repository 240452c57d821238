"""The allocation-free dense solvers of `hydftc.plant.linalg` against numpy.linalg."""

import numpy as np
import pytest

from hydftc.plant.linalg import solve_general, solve_spd

RTOL = 1e-10  # relative agreement with numpy.linalg.solve on well-conditioned systems
SIZES = (1, 2, 3, 6)
SAMPLES = 20  # random systems per size


def random_spd(rng, n):
    """A symmetric positive-definite (n, n) matrix with condition number below about 100."""
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return (q * rng.uniform(0.1, 10.0, n)) @ q.T


@pytest.mark.parametrize("n", SIZES)
def test_solve_spd_matches_numpy(n):
    rng = np.random.default_rng(100 + n)
    for _ in range(SAMPLES):
        a, rhs = random_spd(rng, n), rng.normal(size=n)
        work, out = np.full((n, n), np.nan), np.full(n, np.nan)
        solve_spd(a, rhs, work, out)
        np.testing.assert_allclose(out, np.linalg.solve(a, rhs), rtol=RTOL, atol=1e-12)
        np.testing.assert_allclose(np.tril(work), np.linalg.cholesky(a), rtol=RTOL, atol=1e-12)


def test_solve_spd_reads_only_the_lower_triangle_and_may_solve_in_place():
    rng = np.random.default_rng(7)
    a, rhs = random_spd(rng, 4), rng.normal(size=4)
    expected = np.linalg.solve(a, rhs)
    lower = np.tril(a) + np.triu(np.full((4, 4), 1e30), 1)  # garbage above the diagonal
    work = np.empty((4, 4))
    solve_spd(lower, rhs, work, rhs)  # out aliases rhs
    np.testing.assert_allclose(rhs, expected, rtol=RTOL, atol=1e-12)


@pytest.mark.parametrize("n", SIZES)
def test_solve_general_matches_numpy(n):
    rng = np.random.default_rng(200 + n)
    for _ in range(SAMPLES):
        a = rng.normal(size=(n, n)) + n * np.eye(n)
        rhs = rng.normal(size=n)
        expected = np.linalg.solve(a, rhs)
        out = np.full(n, np.nan)
        solve_general(a.copy(), rhs.copy(), out)
        np.testing.assert_allclose(out, expected, rtol=RTOL, atol=1e-12)


def test_solve_general_pivots_past_a_zero_diagonal():
    a = np.array([[0.0, 2.0, 1.0], [1.0, 0.0, 0.0], [3.0, 1.0, 0.0]])
    x = np.array([1.0, -2.0, 0.5])
    out = np.empty(3)
    solve_general(a.copy(), a @ x, out)
    np.testing.assert_allclose(out, x, rtol=1e-14, atol=1e-15)
