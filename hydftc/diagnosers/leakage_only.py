"""`leakage_only`: the paper's detector (eq. 26) read as a diagnoser.

The paper's threshold on the matched ESO's x5_hat (`hydftc.estimators.fault_detector`) runs
inside the controller; every flag it sets means "internal leakage of this actuator" whatever
moved x5_hat. This diagnoser reads the flags the controller recorded (`Measurements.switch`,
latched 0/1 per valve) and turns each rising flag into an internal-leakage alarm, unchanged:
it is the baseline the isolating diagnoser (`residual_bank`) is compared with.

In the compiled loop (`LeakageOnly.compiled`) it reads the same flags as the law sets them,
every sample: its current alarm is the internal leakage of the valve whose flag rose last,
from the time it rose; the decoded alarms (`hydftc.diagnosers.alarms.decode_alarms`) are then
the offline ones. It changes nothing the law computes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydftc.compiler.diagnosers import register_diagnoser
from hydftc.compiler.jit import per_sample
from hydftc.core.errors import ConfigError
from hydftc.diagnosers.alarms import LOCATION, MODE, TIME, TYPE, location_code, type_code
from hydftc.diagnosers.base import (
    Alarm,
    Diagnoser,
    DiagnoserContext,
    Measurements,
    check_measurements,
)

#: A recorded flag at or above this value is set (flags are 0.0 or 1.0).
SWITCH_ON = 0.5


class LeakageOnly(Diagnoser):
    """Every detector flag is an internal leakage of its actuator (module docstring)."""

    name = "leakage_only"
    description = "the paper's detector (26): every alarm is internal leakage"
    parameters = {}

    def diagnose(self, measurements: Measurements) -> tuple[Alarm, ...]:
        """An internal-leakage alarm at each valve's first set flag, in time order.

        Raises:
            ConfigError: If the measurements carry no detector flags (a controller without
                the paper's detector, or a source that did not record them).
        """
        meas = check_measurements(measurements, self.robot)
        if meas.switch is None:
            raise ConfigError("diagnoser leakage_only: measurements.switch is None; it reads "
                              "the controller's detector flags (eq. 26), which this run lacks")
        alarms = []
        for i, spec in enumerate(self.robot.valve_actuators):
            on = np.flatnonzero(meas.switch[:, i] >= SWITCH_ON)
            if on.size:
                alarms.append(Alarm(float(meas.time[on[0]]), "internal_leakage", spec.name,
                                    math.nan, math.nan, "", math.nan))
        return tuple(sorted(alarms, key=lambda a: a.time))

    def compiled(self, context: DiagnoserContext) -> LeakageOnlyLoop:
        """The compiled form: the law's flags read every sample (module docstring)."""
        robot = context.robot
        locations = np.array([location_code(robot, spec.name)
                              for spec in robot.valve_actuators], dtype=float)
        return LeakageOnlyLoop(float(type_code("internal_leakage")), locations,
                               np.zeros(locations.size))


class LeakageOnlyLoop(NamedTuple):
    """`leakage_only` in the compiled loop.

    Attributes:
        leakage: The type code of internal leakage.
        locations: Location code of each valve's actuator (n_v,).
        raised: Whether each valve's flag has risen (n_v,) [0/1], updated in place.
    """

    leakage: float
    locations: np.ndarray
    raised: np.ndarray


@per_sample
def leakage_only_step(
    leakage: float, locations: np.ndarray, raised: np.ndarray, t: float, q: np.ndarray,
    p1: np.ndarray, p2: np.ndarray, u: np.ndarray, supply: np.ndarray, switch: np.ndarray,
    alarm: np.ndarray,
) -> None:
    """The internal leakage of the valve whose flag rose last, from when it rose."""
    for i in range(raised.shape[0]):  # valves
        if raised[i] == 0.0 and switch[i] >= SWITCH_ON:
            raised[i] = 1.0
            alarm[TIME] = t
            alarm[TYPE] = leakage
            alarm[LOCATION] = locations[i]
            alarm[MODE] = 0.0  # a plant fault: no sensor mode


register_diagnoser(LeakageOnlyLoop, leakage_only_step)
