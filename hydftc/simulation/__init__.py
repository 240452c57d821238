"""The sampled-data closed loop and what it records.

Owns the scenario config (`config`), the scenario built from it (`setup`), the loop and
its trace. May import the layers up to `controllers`.
"""

from hydftc.simulation.closed_loop import LoopSettings
from hydftc.simulation.runner import (
    BACKENDS,
    PreparedRun,
    SimulationOutput,
    loop_settings,
    prepare,
    simulate,
)
from hydftc.simulation.setup import Scenario, build_scenario
from hydftc.simulation.trace import Trace

__all__ = [
    "BACKENDS",
    "LoopSettings",
    "PreparedRun",
    "SimulationOutput",
    "Scenario",
    "Trace",
    "build_scenario",
    "loop_settings",
    "prepare",
    "simulate",
]
