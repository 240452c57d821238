"""One configuration value: its kind, default, unit and allowed range (`Field`, `per_joint`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from hydftc.core.errors import ConfigError

INF = math.inf


@dataclass(frozen=True)
class Field:
    """One configuration value.

    Attributes:
        kind: "float", "int", "bool", "str", "floats" (a scalar or a list of floats), "path",
            "table" (name -> number or array of numbers, the names checked by its reader).
        default: Value used when the key is absent (None: required).
        unit: Unit shown in messages ("" for none).
        low: Lower bound (inclusive unless low_open).
        high: Upper bound (inclusive).
        low_open: Whether the lower bound is excluded.
        choices: Allowed strings for kind "str".
        length: Required list length for "floats" (None: any, scalars allowed).
    """

    kind: str
    default: Any = None
    unit: str = ""
    low: float = -INF
    high: float = INF
    low_open: bool = False
    choices: tuple[str, ...] = ()
    length: int | None = None

    def allowed(self) -> str:
        """Human-readable allowed range."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind in ("str", "path", "bool", "table"):
            return {"str": "a string", "path": "a path string", "bool": "true or false",
                    "table": "a table of name = number or array"}[self.kind]
        left = "(" if self.low_open else "["
        unit = f" {self.unit}" if self.unit else ""
        return f"{left}{_bound(self.low)}, {_bound(self.high)}]{unit}"


def _bound(value: float) -> str:
    """A bound as :g where that is exact (1e+07), else in full (4294967295, not 4.29497e+09)."""
    short = f"{value:g}"
    if float(short) == value or not math.isfinite(value):
        return short
    return str(int(value)) if value == int(value) else repr(value)


def positive(unit: str, default: Any = None, high: float = INF) -> Field:
    """A strictly positive float."""
    return Field("float", default, unit, 0.0, high, low_open=True)


def nonnegative(unit: str, default: Any = None, high: float = INF) -> Field:
    """A non-negative float."""
    return Field("float", default, unit, 0.0, high)


def per_joint(key: str, value: Any, n: int) -> np.ndarray:
    """A scalar setting broadcast to n joints, or a list checked to have n values.

    Args:
        key: Dotted config key, for the error message.
        value: A number or a list of numbers.
        n: Number of joints (or actuators).

    Raises:
        ConfigError: If a list has another length than n.
    """
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ConfigError(f"{key} = {value!r} must be a number or a list of {n} numbers") from None
    if arr.ndim != 1:
        raise ConfigError(f"{key} = {value!r} must be a number or a flat list of {n} numbers")
    if arr.size == 1:
        return np.full(n, arr[0])
    if arr.size != n:
        raise ConfigError(f"{key} has {arr.size} values; the robot has {n} joints")
    return arr
