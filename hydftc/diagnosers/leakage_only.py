"""`leakage_only`: the paper's detector (eq. 26) read as a diagnoser.

The paper's threshold on the matched ESO's x5_hat (`hydftc.estimators.fault_detector`) runs
inside the controller; every flag it sets means "internal leakage of this actuator" whatever
moved x5_hat. This diagnoser reads the flags the controller recorded (`Measurements.switch`,
latched 0/1 per valve) and turns each rising flag into an internal-leakage alarm, unchanged:
it is the baseline the isolating diagnoser (`residual_bank`) is compared with.
"""

from __future__ import annotations

import math

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.diagnosers.base import Alarm, Diagnoser, Measurements, check_measurements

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
