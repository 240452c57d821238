"""The sampled-data closed loop and what it records."""

from hydftc.simulation.closed_loop import LoopSettings
from hydftc.simulation.runner import BACKENDS, RunResult, loop_settings, simulate
from hydftc.simulation.setup import Scenario, build_scenario
from hydftc.simulation.trace import Trace

__all__ = [
    "BACKENDS",
    "LoopSettings",
    "RunResult",
    "Scenario",
    "Trace",
    "build_scenario",
    "loop_settings",
    "simulate",
]
