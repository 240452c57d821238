"""The tracer: exact folding, shared sub-expressions, dead code, and refused branches."""

import numba as nb
import numpy as np
import pytest

from hydftc.compiler.branchless import select
from hydftc.compiler.tracer import (
    Tape,
    TracingError,
    pure_python,
    store_lines,
    symbolic_array,
)

ZERO_ONE_MATRIX = np.array([[0.0, 1.0, -1.0], [2.5, 0.0, 1.0]])


@nb.njit
def _row_sums(matrix, x, out):
    for r in range(matrix.shape[0]):
        total = 0.0
        for k in range(matrix.shape[1]):
            total += matrix[r, k] * x[k]
        out[r] = total


@nb.njit
def _kernel(matrix, kinds, x, out):
    """Calls another kernel, branches on constants, uses sqrt and division."""
    _row_sums(matrix, x, out)
    for r in range(out.shape[0]):
        if kinds[r] == 1:
            out[r] = np.sqrt(out[r] * out[r] + 1.0) / (x[0] - 0.0)
        else:
            out[r] = (0.0 - out[r]) * 1.0 + x[1] * x[2] - x[1] * x[2]


def _traced_function(kinds):
    tape = Tape()
    x = symbolic_array(tape, "x", 3)
    out = np.full(2, 0.0, dtype=object)
    pure_python(_kernel)(ZERO_ONE_MATRIX, kinds, x, out)
    lines = store_lines(tape, "out", out)
    source = "def traced(x, out):\n" + "".join(f"    {line}\n" for line in lines)
    namespace = {"np": np}
    exec(source, namespace)
    return namespace["traced"], lines


@pytest.mark.parametrize("kinds", [np.array([1, 0]), np.array([0, 1])])
def test_traced_code_is_bit_identical_to_the_kernel(kinds):
    traced, _ = _traced_function(kinds)
    rng = np.random.default_rng(3)
    for _ in range(500):
        x = rng.normal(size=3) * 10.0 ** rng.integers(-5, 5, size=3)
        expected, actual = np.zeros(2), np.zeros(2)
        _kernel.py_func(ZERO_ONE_MATRIX, kinds, x, expected)
        traced(x, actual)
        assert np.array_equal(actual, expected)


def test_folding_drops_exact_identities_and_shares_repeats():
    _, lines = _traced_function(np.array([0, 0]))
    text = "\n".join(lines)
    assert "0.0" not in text and "* 1.0" not in text and "* (-1.0)" not in text
    # x[1] * x[2] appears twice in the kernel, once on the tape
    products = [line for line in lines if line.endswith("t1 * t2")]
    assert len(products) == 1


def test_unused_values_are_dropped():
    tape = Tape()
    x = symbolic_array(tape, "x", 2)
    unused = x[0] * x[1]  # noqa: F841
    used = x[0] + 2.0
    lines = store_lines(tape, "out", [used])
    assert lines == ["t0 = x[0]", "t3 = t0 + 2.0", "out[0] = t3"]


def test_constants_round_trip_exactly():
    tape = Tape()
    x = symbolic_array(tape, "x", 1)
    value = 0.1 + 0.2  # 0.30000000000000004
    lines = store_lines(tape, "out", [x[0] * value, -value])
    assert "0.30000000000000004" in lines[1] and lines[-1] == "out[1] = (-0.30000000000000004)"


def test_branch_on_a_traced_value_is_refused():
    @nb.njit
    def branchy(x, out):
        out[0] = x[0] if x[0] > 0.0 else -x[0]

    tape = Tape()
    line = branchy.py_func.__code__.co_firstlineno + 2
    where = rf"branchy \(test_compiler_tracer.py:{line}\) branches on the traced value t1; write"
    with pytest.raises(TracingError, match=where):  # t1: x[0] > 0
        pure_python(branchy)(symbolic_array(tape, "x", 1), np.zeros(1, dtype=object))


def test_non_finite_constant_is_refused():
    tape = Tape()
    x = symbolic_array(tape, "x", 1)
    with pytest.raises(TracingError, match="constant inf"):
        store_lines(tape, "out", [x[0] * np.inf])


@nb.njit
def _valve_like(x, out):
    forward = x[0] >= 0.0
    out[0] = select(forward, x[1] - x[2], x[2] - 1.5) * x[0]
    out[1] = select(True, x[1], x[2])  # known while tracing: no conditional recorded


def test_select_is_recorded_as_one_conditional_expression():
    tape = Tape()
    out = np.full(2, 0.0, dtype=object)
    pure_python(_valve_like)(symbolic_array(tape, "x", 3), out)
    lines = store_lines(tape, "out", out)
    assert sum(" if " in line for line in lines) == 1 and lines[-1] == "out[1] = t1"
    namespace = {}
    exec("def traced(x, out):\n" + "".join(f"    {line}\n" for line in lines), namespace)
    for x0 in (-2.0, 0.0, 3.0):
        x = np.array([x0, 0.7, 0.2])
        expected, actual = np.zeros(2), np.zeros(2)
        _valve_like(x, expected)
        namespace["traced"](x, actual)
        assert np.array_equal(actual, expected)
