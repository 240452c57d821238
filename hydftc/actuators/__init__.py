"""Hydraulic actuator layer: servo valve, chambers and internal leakage (eqs. 5-9), end stops.

Owns the per-actuator parameters as arrays and the force-dynamics terms f1, f2, f3. May import
`core`, `compiler` and `model`.
"""

from hydftc.actuators.end_stop import (
    EndStopEvent,
    end_stop_events,
    end_stop_force,
    end_stop_parameters,
)
from hydftc.actuators.force_dynamics import (
    leakage_regressor,
    motion_and_leakage_rate,
    stiffness,
    valve_authority,
)
from hydftc.actuators.hydraulics import (
    chamber_volumes,
    leakage_flow,
    pressure_rates,
    signed_root,
    smooth_friction,
    smooth_sign,
    valve_flows,
)
from hydftc.actuators.parameters import (
    KIND_CYLINDER,
    KIND_LINKAGE,
    KIND_ROTARY,
    ActuatorArrays,
    actuator_arrays,
    cylinder_arrays,
)

__all__ = [
    "KIND_CYLINDER",
    "KIND_LINKAGE",
    "KIND_ROTARY",
    "ActuatorArrays",
    "EndStopEvent",
    "actuator_arrays",
    "cylinder_arrays",
    "chamber_volumes",
    "end_stop_events",
    "end_stop_force",
    "end_stop_parameters",
    "leakage_flow",
    "leakage_regressor",
    "motion_and_leakage_rate",
    "pressure_rates",
    "signed_root",
    "smooth_friction",
    "smooth_sign",
    "stiffness",
    "valve_authority",
    "valve_flows",
]
