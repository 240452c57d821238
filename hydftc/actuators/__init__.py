"""Hydraulic actuator layer: servo valve, chambers, leakage (eqs. 5-9), cavitation, end stops.

Owns the per-actuator parameters as arrays and the force-dynamics terms f1, f2, f3. May import
`core`, `compiler` and `model`.
"""

from hydftc.actuators.cavitation import (
    REFERENCE_PRESSURE,
    cavitating_pressure_rate,
    effective_bulk_modulus,
)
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
    net_chamber_flows,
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
    "REFERENCE_PRESSURE",
    "ActuatorArrays",
    "EndStopEvent",
    "actuator_arrays",
    "cylinder_arrays",
    "cavitating_pressure_rate",
    "chamber_volumes",
    "effective_bulk_modulus",
    "end_stop_events",
    "end_stop_force",
    "end_stop_parameters",
    "leakage_flow",
    "leakage_regressor",
    "motion_and_leakage_rate",
    "net_chamber_flows",
    "pressure_rates",
    "signed_root",
    "smooth_friction",
    "smooth_sign",
    "stiffness",
    "valve_authority",
    "valve_flows",
]
