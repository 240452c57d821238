"""Small dense linear algebra for the compiled hot path (no allocation)."""

from __future__ import annotations

import numpy as np

from hydftc.compiler.jit import compiled, per_sample


@per_sample
def solve_spd(a: np.ndarray, rhs: np.ndarray, work: np.ndarray, out: np.ndarray) -> None:
    """Solve a x = rhs for symmetric positive-definite a by Cholesky.

    Args:
        a: Matrix (n, n), only its lower triangle is read.
        rhs: Right-hand side (n,).
        work: Scratch (n, n), receives the Cholesky factor.
        out: Solution (n,); may alias rhs.
    """
    n = a.shape[0]
    for j in range(n):
        diag = a[j, j]
        for k in range(j):
            diag -= work[j, k] * work[j, k]
        work[j, j] = np.sqrt(diag)
        for i in range(j + 1, n):
            value = a[i, j]
            for k in range(j):
                value -= work[i, k] * work[j, k]
            work[i, j] = value / work[j, j]
    for i in range(n):
        value = rhs[i]
        for k in range(i):
            value -= work[i, k] * out[k]
        out[i] = value / work[i, i]
    for i in range(n - 1, -1, -1):
        value = out[i]
        for k in range(i + 1, n):
            value -= work[k, i] * out[k]
        out[i] = value / work[i, i]


@compiled
def solve_general(a: np.ndarray, rhs: np.ndarray, out: np.ndarray) -> None:
    """Solve a x = rhs by Gaussian elimination with partial pivoting; a and rhs are overwritten.

    Args:
        a: Matrix (n, n), destroyed.
        rhs: Right-hand side (n,), destroyed.
        out: Solution (n,).
    """
    n = a.shape[0]
    for col in range(n):
        pivot = col
        for row in range(col + 1, n):
            if abs(a[row, col]) > abs(a[pivot, col]):
                pivot = row
        if pivot != col:
            for k in range(n):
                a[col, k], a[pivot, k] = a[pivot, k], a[col, k]
            rhs[col], rhs[pivot] = rhs[pivot], rhs[col]
        for row in range(col + 1, n):
            factor = a[row, col] / a[col, col]
            for k in range(col, n):
                a[row, k] -= factor * a[col, k]
            rhs[row] -= factor * rhs[col]
    for row in range(n - 1, -1, -1):
        value = rhs[row]
        for k in range(row + 1, n):
            value -= a[row, k] * out[k]
        out[row] = value / a[row, row]
