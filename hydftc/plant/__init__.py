"""The plant: its state, description, compiled form, derivative, RK4 / BS3 and checks.

State [q (n), v (n), P1 (n_v), P2 (n_v), spool (2 n_v)] for n joints and n_v valves.

May import the layers up to `scenario` and `faults`; nothing of the estimators or controllers.
"""

from hydftc.core.deprecation import renamed_attributes
from hydftc.plant.build import build_plant
from hydftc.plant.checks import STATUS_OK, check_state, describe_failure
from hydftc.plant.contacts import recorded_contact_forces
from hydftc.plant.dynamics import plant_derivative, plant_kinematics
from hydftc.plant.geometry import actuator_geometry
from hydftc.plant.integrator import (
    INTEGRATORS,
    StepControl,
    advance,
    bs3_sample,
    integrate_sample,
    rk4_step,
)
from hydftc.plant.kernels import compile_plant
from hydftc.plant.oracle import oracle_derivative
from hydftc.plant.parameters import PlantDescription, PlantParams, PlantWorkspace, make_workspace

__all__ = [
    "INTEGRATORS",
    "STATUS_OK",
    "PlantDescription",
    "PlantParams",
    "PlantWorkspace",
    "StepControl",
    "actuator_geometry",
    "advance",
    "bs3_sample",
    "build_plant",
    "check_state",
    "compile_plant",
    "describe_failure",
    "integrate_sample",
    "make_workspace",
    "plant_derivative",
    "plant_kinematics",
    "oracle_derivative",
    "recorded_contact_forces",
    "rk4_step",
]

__getattr__ = renamed_attributes(__name__, {
    "reference_derivative": "hydftc.plant.oracle:oracle_derivative",  # deprecated in 0.2.0
})
