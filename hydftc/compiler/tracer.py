"""Straight-line code from a numba kernel by tracing its Python source on symbolic scalars.

``pure_python(kernel)(...)`` runs the Python body of a numba kernel (and of every kernel it calls)
on object arrays whose entries are `Symbol`s (`symbolic_array`) instead of numbers; each
arithmetic operation on a symbol appends one line to their `Tape`, and `store_lines` turns the
tape into the assignments that compute the outputs. Values that do not depend on the symbolic
inputs (the robot's geometry, its inertias) are computed on the spot, so the tape holds only the
operations that depend on the inputs.

The result is bit-identical to the kernel it was traced from: the tape keeps every operation in
the kernel's own order and association, computes constant sub-expressions with the same IEEE
double arithmetic, and drops only operations whose result is exact (x + 0, x - 0, 0 - x, x * 0,
x * 1, x * -1, x / 1). The liberties are the sign of a zero result (0 + -0 is +0 in the kernel,
-0 here), which changes no later value short of a division by that zero, and x * 0 = 0 where x
would be infinite or NaN at run time (a state the plant's divergence check stops anyway).
The "same IEEE arithmetic" holds for + - * / and sqrt, which are correctly rounded everywhere;
a transcendental function (cos, sin, tanh, exp, pow) of a constant is computed here by numpy, whose
routines may differ in the last bit from the libm that numba calls, so a traced kernel applies
those to traced values only (the kernels traced today do: their sin and cos are of q).

A traced kernel may branch only on values known while tracing (joint kinds, parent indices); a
branch on a symbolic value raises `TracingError`. A choice that depends on the data is written as
`hydftc.compiler.branchless.select(condition, a, b)`, which the tape records as
``a if condition else b``.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np
from numba.core.registry import CPUDispatcher

from hydftc.compiler.branchless import select
from hydftc.core.errors import HydftcError


class TracingError(HydftcError, TypeError):
    """A kernel did something the tracer cannot record (e.g. branched on a traced value)."""


class Tape:
    """The recorded operations: one assignment per line, common sub-expressions shared."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self._known: dict[str, Symbol] = {}

    def symbol(self, expression: str) -> Symbol:
        """The symbol holding `expression`, recorded once (hash-consed)."""
        known = self._known.get(expression)
        if known is not None:
            return known
        result = Symbol(self, f"t{len(self.lines)}")
        self.lines.append(f"{result.name} = {expression}")
        self._known[expression] = result
        return result


def _literal(value: float) -> str:
    """Exact source text of a double (repr round-trips), negative values parenthesised."""
    text = repr(float(value))
    if text in ("inf", "-inf", "nan"):
        raise TracingError(f"constant {text} in a traced kernel")
    return f"({text})" if text.startswith("-") else text


def _text(value) -> str:
    return value.name if isinstance(value, Symbol) else _literal(value)


def _tape(a, b) -> Tape:
    return a.tape if isinstance(a, Symbol) else b.tape


def _is_constant(value, constant: float) -> bool:
    return not isinstance(value, Symbol) and value == constant


# The arithmetic below is what Symbol's operators record: one operand at least is a Symbol.


def _add(a, b):
    """Sum a + b, folded where exact."""
    if _is_constant(a, 0.0):
        return b
    if _is_constant(b, 0.0):
        return a
    return _tape(a, b).symbol(f"{_text(a)} + {_text(b)}")


def _subtract(a, b):
    """Difference a - b, folded where exact."""
    if _is_constant(b, 0.0):
        return a
    if _is_constant(a, 0.0):
        return _negate(b)
    return _tape(a, b).symbol(f"{_text(a)} - {_text(b)}")


def _multiply(a, b):
    """Product a * b, folded where exact (a finite factor times 0 is 0)."""
    for constant, other in ((a, b), (b, a)):
        if _is_constant(constant, 0.0):
            return 0.0
        if _is_constant(constant, 1.0):
            return other
        if _is_constant(constant, -1.0):
            return _negate(other)
    return _tape(a, b).symbol(f"{_text(a)} * {_text(b)}")


def _divide(a, b):
    """Quotient a / b, folded where exact."""
    if _is_constant(b, 1.0):
        return a
    return _tape(a, b).symbol(f"{_text(a)} / {_text(b)}")


def _power(a, b):
    """Power a ** b (never folded)."""
    return _tape(a, b).symbol(f"{_text(a)} ** {_text(b)}")


def _compare(a, operator: str, b):
    """A traced condition ``a <operator> b``, usable only through `traced_select`."""
    return _tape(a, b).symbol(f"{_text(a)} {operator} {_text(b)}")


def traced_select(condition, if_true, if_false):
    """`hydftc.compiler.branchless.select` on the tape: decided now if the condition is known."""
    if not isinstance(condition, Symbol):
        return if_true if condition else if_false
    if if_true is if_false or (not isinstance(if_true, Symbol)
                               and not isinstance(if_false, Symbol) and if_true == if_false):
        return if_true
    tape = condition.tape
    return tape.symbol(f"{_text(if_true)} if {condition.name} else {_text(if_false)}")


def _negate(a: Symbol) -> Symbol:
    """-a."""
    return a.tape.symbol(f"-{a.name}")


class Symbol:
    """A traced double: arithmetic on it records a line on its tape."""

    __slots__ = ("name", "tape")

    def __init__(self, tape: Tape, name: str) -> None:
        self.tape = tape
        self.name = name

    def __add__(self, other):
        return _add(self, other)

    def __radd__(self, other):
        return _add(other, self)

    def __sub__(self, other):
        return _subtract(self, other)

    def __rsub__(self, other):
        return _subtract(other, self)

    def __mul__(self, other):
        return _multiply(self, other)

    def __rmul__(self, other):
        return _multiply(other, self)

    def __truediv__(self, other):
        return _divide(self, other)

    def __rtruediv__(self, other):
        return _divide(other, self)

    def __neg__(self):
        return _negate(self)

    def __pow__(self, other):
        return _power(self, other)

    def __rpow__(self, other):
        return _power(other, self)

    def __lt__(self, other):
        return _compare(self, "<", other)

    def __le__(self, other):
        return _compare(self, "<=", other)

    def __gt__(self, other):
        return _compare(self, ">", other)

    def __ge__(self, other):
        return _compare(self, ">=", other)

    def __pos__(self):
        return self

    def _call(self, function: str):
        return self.tape.symbol(f"{function}({self.name})")

    # numpy's ufuncs on object arrays and scalars call the method of the same name
    def sqrt(self):
        """Record np.sqrt."""
        return self._call("np.sqrt")

    def cos(self):
        """Record np.cos."""
        return self._call("np.cos")

    def sin(self):
        """Record np.sin."""
        return self._call("np.sin")

    def tanh(self):
        """Record np.tanh."""
        return self._call("np.tanh")

    def exp(self):
        """Record np.exp."""
        return self._call("np.exp")

    def _branch(self, *_):
        raise TracingError(
            f"{_kernel_line()} branches on the traced value {self.name}; write the choice "
            "with hydftc.compiler.branchless.select"
        )

    __bool__ = __eq__ = __ne__ = _branch
    __hash__ = object.__hash__

    def __float__(self):
        raise TracingError(f"{_kernel_line()} converts the traced value {self.name} to float")


def _kernel_line() -> str:
    """Where the traced kernel that called a refused `Symbol` method is: "name (file:line)"."""
    frame = sys._getframe(2)  # the kernel <- the Symbol method <- here
    return f"{frame.f_code.co_name} ({Path(frame.f_code.co_filename).name}:{frame.f_lineno})"


def pure_python(kernel: Callable) -> Callable:
    """The Python body of a numba kernel, calling the Python bodies of the kernels it uses."""
    function = getattr(kernel, "py_func", kernel)
    namespace = dict(function.__globals__)
    for name in function.__code__.co_names:
        value = namespace.get(name)
        if value is select:
            namespace[name] = traced_select
        elif value is not None and (isinstance(value, CPUDispatcher) or _is_own_function(value)):
            # the latter: a kernel under NUMBA_DISABLE_JIT=1
            namespace[name] = pure_python(value)
    return types.FunctionType(
        function.__code__, namespace, function.__name__, function.__defaults__,
        function.__closure__,
    )


def _is_own_function(value) -> bool:
    """A plain Python function of this package (what a kernel is under NUMBA_DISABLE_JIT=1)."""
    return isinstance(value, types.FunctionType) and value.__module__.startswith("hydftc.")


def symbolic_array(tape: Tape, name: str, size: int) -> np.ndarray:
    """An object array whose entry i is the input ``name[i]``."""
    out = np.empty(size, dtype=object)
    for i in range(size):
        out[i] = tape.symbol(f"{name}[{i}]")
    return out


def scratch_like(array: np.ndarray) -> np.ndarray:
    """An object array of zeros (floats) with the shape of `array`, for traced scratch space."""
    return np.full(array.shape, 0.0, dtype=object)


def store_lines(tape: Tape, target: str, values: Iterable) -> list[str]:
    """Lines ``target[k] = value`` for the traced outputs, then drop unused tape lines."""
    stores = [f"{target}[{k}] = {_text(value)}" for k, value in enumerate(values)]
    return _live_lines(tape.lines, stores) + stores


def _live_lines(lines: list[str], stores: list[str]) -> list[str]:
    """The tape lines some store depends on (dead-code elimination, order kept)."""
    needed = {word for store in stores for word in _names(store.split(" = ", 1)[1])}
    live = []
    for line in reversed(lines):
        name, expression = line.split(" = ", 1)
        if name in needed:
            live.append(line)
            needed.update(_names(expression))
    return live[::-1]


def _names(expression: str) -> set[str]:
    """Temporaries (t<k>) an expression reads."""
    cleaned = expression.replace("(", " ").replace(")", " ").replace("-", " ")
    return {word for word in cleaned.split() if word.startswith("t") and word[1:].isdigit()}
