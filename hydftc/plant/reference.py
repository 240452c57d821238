"""Deprecated: `hydftc.plant.oracle` (the Pinocchio plant is called the oracle since 0.2.0)."""

from hydftc.core.deprecation import renamed_attributes

__getattr__ = renamed_attributes(__name__, {
    "reference_derivative": "hydftc.plant.oracle:oracle_derivative",
})
