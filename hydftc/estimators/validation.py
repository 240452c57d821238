"""Checks shared by the estimator factories; each failure is a one-line ConfigError."""

from __future__ import annotations

import math

import numpy as np

from hydftc.core.errors import ConfigError


def positive_vector(name: str, value, unit: str) -> np.ndarray:
    """A scalar or 1-D array of finite values > 0, one per channel, as float64 (m,).

    Args:
        name: Parameter name for the message.
        value: The value given.
        unit: Unit for the message, e.g. "1/s".
    """
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
    except (TypeError, ValueError):
        raise ConfigError(f"{name} = {value!r} must be a number or a list of numbers [{unit}]"
                          ) from None
    if arr.ndim != 1 or arr.size == 0:
        raise ConfigError(
            f"{name} must be a scalar or a non-empty 1-D array (one per channel) [{unit}]; got "
            f"shape {np.shape(value)}"
        )
    bad = np.flatnonzero(~(np.isfinite(arr) & (arr > 0.0)))
    if bad.size:
        i = int(bad[0])
        raise ConfigError(
            f"{name}[{i}] = {float(arr[i])!r} [{unit}] out of range; allowed (0, inf) {unit}"
        )
    return arr


def bounded_scalar(name: str, value, unit: str, allow_zero: bool = False) -> float:
    """A finite number > 0 (or >= 0 with allow_zero), e.g. a period [s] or a time [s]."""
    allowed = f"{'[' if allow_zero else '('}0, inf) {unit}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        message = f"{name} = {value!r} [{unit}] is not a number; allowed {allowed}"
        raise ConfigError(message) from None
    if not (math.isfinite(v) and (v > 0.0 or (allow_zero and v == 0.0))):
        raise ConfigError(f"{name} = {v!r} [{unit}] out of range; allowed {allowed}")
    return v
