"""The model layer: a URDF with its hydraulic annotation -> :class:`Robot`."""

from hydftc.model.annotations import NAMESPACE, ActuatorSpec
from hydftc.model.robot import Robot, StateShapeError, load_robot

__all__ = ["NAMESPACE", "ActuatorSpec", "Robot", "StateShapeError", "load_robot"]
