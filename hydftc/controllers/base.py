"""What a controller is: a sampled-data law from (q, P1, P2) to valve voltages."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, NamedTuple

import numpy as np

from hydftc.actuators.valve import ValveDynamics
from hydftc.model.robot import Robot
from hydftc.plant.parameters import PlantParams
from hydftc.scenario.reference import Reference


class ControllerContext(NamedTuple):
    """What a controller factory is given.

    Attributes:
        robot: The loaded robot (Pinocchio model and actuator specs, nominal parameters).
        model: The nominal plant as compiled arrays (no disturbances).
        reference: The desired joint trajectory.
        period: Controller sample period [s].
        settings: The resolved `[controller]` section of the scenario.
        valves: The scenario's `[valve]` section, the controller's nominal spool where
            ``controller.valve_model = "lag"`` (`hydftc.controllers.spool`); None: the
            defaults of `hydftc.actuators.valve.ideal_valves`.
    """

    robot: Robot
    model: PlantParams
    reference: Reference
    period: float
    settings: dict[str, Any]
    valves: ValveDynamics | None = None


class Estimates(NamedTuple):
    """What a controller believes, recorded beside the truth (NaN where it has no estimate).

    Attributes:
        mismatched: Mismatched-disturbance estimate x4_hat (n,) [rad/s^2].
        matched: Matched-disturbance estimate x5_hat (n,) [N/s].
        leakage: Identified leakage coefficient (n,) [m^3/(s sqrt(Pa))].
        switch: Fault-detection switching term s (n,) [0/1].
    """

    mismatched: np.ndarray
    matched: np.ndarray
    leakage: np.ndarray
    switch: np.ndarray


class Controller(ABC):
    """A sampled-data controller.

    Subclasses implement `reset` and `step`. The simulation calls `step` once per controller
    period with the measurements Assumption 2 allows and saturates the result to the valve
    limits (eq. 39). A controller whose `compiled()` returns a law runs inside the compiled loop.
    """

    @abstractmethod
    def reset(self) -> None:
        """Return to the initial state (before the first sample)."""

    @abstractmethod
    def step(self, t: float, q: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
        """Valve voltages u (n,) [V] for the sample at t [s].

        On the Python loop q, p1 and p2 are views of one array that the loop overwrites at
        the next sample (a copy of the measurements: writing into them changes no record);
        copy what the law keeps across samples (docs/assumptions.md A190).

        Args:
            t: Sample time [s].
            q: Measured joint positions (n,) [rad].
            p1: Measured chamber-1 pressures (n,) [Pa].
            p2: Measured chamber-2 pressures (n,) [Pa].
        """

    def estimates(self) -> Estimates | None:
        """The current estimates, or None if the controller has none."""
        return None

    def compiled(self) -> Any | None:
        """The law for the compiled loop, or None (the Python loop calls `step`).

        Either a `hydftc.controllers.kernel.ControllerKernel` (your own compiled law in one flat
        memory, declared by a `hydftc.controllers.interface.Layout`; a step written in plain
        Python with `hydftc.controllers.law` returns one: docs/recipes/controller.md) or the
        built-in law's `hydftc.controllers.backstepping.BacksteppingLaw`.
        """
        return None
