"""The model layer: a URDF with its hydraulic annotation -> :class:`Robot`.

Owns the annotation's parsing and checks, the Pinocchio model, the joint tree, linkages and
valve groups: the Robot's joints (n), valves (n_v) and the cylinders and motors on them. May
import `core` and `compiler` only.
"""

from hydftc.model.annotations import NAMESPACE, ActuatorSpec
from hydftc.model.robot import Robot, StateShapeError, load_robot

__all__ = ["NAMESPACE", "ActuatorSpec", "Robot", "StateShapeError", "load_robot"]
