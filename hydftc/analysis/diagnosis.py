"""Diagnosis of recorded runs: the measurements a run's controller saw, and diagnosers on them.

`measurements_of` turns a run's `Trace` into the diagnosers' input: the *measured* channels
(`measured_position`, `measured_pressure_cap`, `measured_pressure_rod`: with the sensor noise
and the sensor faults the controller saw), the applied commands, the record times and the
controller's detector flags. The true state (`position`, `pressure_cap`, ...) and the true fault
values are never read.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.diagnosers import Alarm, Measurements, registry
from hydftc.model.robot import Robot
from hydftc.simulation.trace import Trace

#: The Trace fields a diagnoser's input is made of (and nothing else).
MEASURED_FIELDS = ("time", "measured_position", "measured_pressure_cap",
                   "measured_pressure_rod", "command", "switch")


def measurements_of(trace: Trace, start: float = 0.0) -> Measurements:
    """The measured channels of a recorded run from `start` [s] on.

    Raises:
        ConfigError: If the trace has no measured channels (a record written before they were
            recorded: all NaN).
    """
    values = {name: np.asarray(getattr(trace, name)) for name in MEASURED_FIELDS}
    keep = np.isfinite(values["time"]) & (values["time"] >= start)
    if not keep.any() or np.isnan(values["measured_position"][keep]).all():
        raise ConfigError("trace: no measured channels recorded (measured_position is NaN); "
                          "re-run the scenario with this hydftc to record them")
    switch = values["switch"][keep]
    return Measurements(
        time=values["time"][keep], q=values["measured_position"][keep],
        p1=values["measured_pressure_cap"][keep], p2=values["measured_pressure_rod"][keep],
        u=values["command"][keep], supply_pressure=None,
        switch=None if np.isnan(switch).all() else np.nan_to_num(switch),
    )


def diagnose_trace(
    trace: Trace, robot: Robot, diagnoser: str = "residual_bank", **params: Any
) -> tuple[Alarm, ...]:
    """Run the registered `diagnoser` with `params` on a recorded run's measurements."""
    return registry.make(diagnoser, robot, **params).diagnose(measurements_of(trace))
