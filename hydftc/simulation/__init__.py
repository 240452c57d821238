"""The sampled-data closed loop and what it records.

Owns the scenario config (`config`), the scenario built from it (`setup`), the loop and
its trace, and the compiled half of a loop driven from Python (`stepper`: the Python backend
and the Gymnasium environment). May import the layers up to `controllers`.
"""

from hydftc.core.deprecation import renamed_attributes
from hydftc.simulation.closed_loop import LoopSettings
from hydftc.simulation.runner import (
    BACKENDS,
    PreparedRun,
    SimulationOutput,
    loop_settings,
    prepare,
    run_closed_loop,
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
    "run_closed_loop",
]

# `hydftc.simulate` is the one `simulate` (a RunResult); this one returned a SimulationOutput.
__getattr__ = renamed_attributes(__name__, {"simulate": "hydftc.simulation.runner:run_closed_loop"})
