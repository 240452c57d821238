"""Run one controller on one scenario and return the recorded result."""

from __future__ import annotations

import math
import time
from typing import Any, NamedTuple

import numpy as np

from hydftc.actuators.end_stop import EndStopEvent
from hydftc.compiler.diagnosers import registered_diagnoser
from hydftc.compiler.handles import by_handle
from hydftc.compiler.parallel import compile_side_by_side
from hydftc.controllers.base import ControllerContext
from hydftc.controllers.kernel import ControllerKernel, compiled_law, kernel_law
from hydftc.controllers.registry import ControllerRegistry
from hydftc.controllers.registry import registry as default_registry
from hydftc.core.deprecation import renamed_attributes, warn_renamed
from hydftc.core.errors import ConfigError, RegistryError, SimulationError
from hydftc.diagnosers.base import DiagnoserContext
from hydftc.diagnosers.kernel import DiagnoserKernel, kernel_diagnoser
from hydftc.diagnosers.registry import DiagnoserRegistry
from hydftc.diagnosers.registry import registry as default_diagnosers
from hydftc.plant.checks import STATUS_OK, describe_failure, recorded_end_stop_events
from hydftc.plant.contacts import recorded_contact_forces
from hydftc.plant.integrator import ACCEPTED, INTEGRATORS, REJECTED, RK4, StepControl
from hydftc.plant.kernels import compile_plant
from hydftc.plant.parameters import PlantParams, make_workspace
from hydftc.scenario.contact import contact_count
from hydftc.simulation.closed_loop import (
    Buffers,
    LoopSettings,
    Truth,
    compile_jobs,
    make_buffers,
    run_compiled,
    run_oracle,
)
from hydftc.simulation.setup import Scenario, build_valves
from hydftc.simulation.stepper import run_python
from hydftc.simulation.trace import (
    Trace,
    allocate_trace,
    available_memory,
    check_trace_memory,
)

BACKENDS = ("compiled", "python", "oracle")
#: Backend names of before 0.2.0, still accepted with a DeprecationWarning (until 0.3.0).
DEPRECATED_BACKENDS = {"reference": "oracle"}
#: What a ``backend`` argument may be: a backend or a deprecated name of one.
BACKEND_CHOICES = (*BACKENDS, *DEPRECATED_BACKENDS)


class SimulationOutput(NamedTuple):
    """What the closed loop produced for one run (wrapped by `hydftc.results.run_result.RunResult`).

    Attributes:
        controller: Registered name of the controller.
        config: The resolved configuration of the scenario.
        trace: Recorded signals.
        wall_time: Wall-clock time of the simulation itself [s].
        backend: "compiled", "python" or "oracle".
        joint_names: The robot's joint names, q order.
        actuator_names: The robot's actuator names, column order of the actuator signals.
        end_stops: Contacts with the stroke ends, from the recorded positions (empty with
            simulation.on_limit = "stop": a contact stops the run).
        plant_steps: (accepted, rejected) plant integration steps of the run [-] (RK4: every
            step is accepted).
    """

    controller: str
    config: dict
    trace: Trace
    wall_time: float
    backend: str
    joint_names: tuple[str, ...] = ()
    actuator_names: tuple[str, ...] = ()
    end_stops: tuple[EndStopEvent, ...] = ()
    plant_steps: tuple[int, int] = (0, 0)

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second [-]."""
        return self.config["simulation"]["duration"] / self.wall_time


class PreparedRun(NamedTuple):
    """A run ready to start: the loop, its arguments and what it needs afterwards."""

    loop: Any
    arguments: tuple
    backend: str
    settings: LoopSettings
    scenario: Scenario
    plant: PlantParams  # the scenario's plant, compiled in this process
    truth: Truth
    x: np.ndarray
    trace: Trace
    controller: Any = None  # kept alive: a compiled law is called by its address
    diagnoser: Any = None  # likewise: the compiled diagnoser's memory and cfunc


def _loop(backend: str, compiled, law, diagnoser, robot, truth: Truth, settings: LoopSettings,
          x, trace: Trace, buf) -> tuple:
    """The loop that runs the law, its arguments and the backend used.

    `compiled` (see `compiled_law`) runs in the compiled loop (a `ControllerKernel` as its
    `KernelLaw`); otherwise `law.step` runs on the Python loop, with the Pinocchio oracle
    plant for backend "oracle".
    """
    if isinstance(compiled, ControllerKernel):
        n, n_v = buf.q.shape[0], buf.u.shape[0]  # joints, valves
        compiled = kernel_law(compiled, n, n_v, f"robot '{robot.name}'")
    if compiled is not None:
        return run_compiled, (truth, settings, compiled, diagnoser, x, trace, buf), "compiled"
    if backend == "oracle":
        return run_oracle, (truth, settings, law, diagnoser, robot, x, trace, buf), "oracle"
    return run_python, (truth, settings, law, diagnoser, x, trace, buf), "python"


def compiled_diagnoser(
    config: dict, context: DiagnoserContext, registry: DiagnoserRegistry = default_diagnosers,
) -> tuple:
    """The diagnoser of ``diagnosis.diagnoser`` as the loop runs it (registered, or by address).

    Raises:
        ConfigError: If the name is not registered (the message lists the registered ones),
            or the diagnoser has no compiled form or returns something the loop cannot run.
    """
    name = config["diagnosis"]["diagnoser"]
    try:
        diagnoser = registry.make(name, context.robot)
    except RegistryError as err:
        raise ConfigError(f"diagnosis.diagnoser: {err}") from None
    compiled = diagnoser.compiled(context)
    where = f"diagnosis.diagnoser = {name!r}"
    if isinstance(compiled, DiagnoserKernel):
        return kernel_diagnoser(compiled, len(context.robot.valve_actuators), where)
    if compiled is None:
        raise ConfigError(f"{where} runs on recorded runs only (hydftc.analysis.diagnosis); "
                          "in the loop: a diagnoser whose compiled() returns its compiled form")
    if registered_diagnoser(compiled) is None:
        raise ConfigError(f"{where}: compiled() returned {type(compiled).__name__}; allowed: a "
                          "DiagnoserKernel or a diagnoser registered with "
                          "hydftc.compiler.diagnosers")
    return compiled


def loop_compilations() -> int:
    """How many times this process compiled a closed loop instead of loading it from cache."""
    return sum(run_compiled.stats.cache_misses.values())


def loop_settings(config: dict) -> LoopSettings:
    """Timing and noise settings from the `[simulation]` and `[noise]` sections."""
    sim = config["simulation"]
    period = sim["controller_period"]
    substeps = max(1, round(period / sim["plant_step"]))
    if not math.isclose(substeps * sim["plant_step"], period, rel_tol=1e-9):
        raise ConfigError(
            f"simulation.controller_period = {period} s must be an integer multiple of "
            f"simulation.plant_step = {sim['plant_step']} s"
        )
    record_every = max(1, round(sim["record_period"] / period))
    noise = config["noise"]
    integration = StepControl(INTEGRATORS.index(sim["integrator"]), period, period / substeps,
                              substeps, sim["rtol"], sim["atol"])
    return LoopSettings(
        period=period,
        plant_step=integration.step,
        substeps=substeps,
        samples=round(sim["duration"] / period),
        record_every=record_every,
        position_std=noise["position_std"],
        pressure_std=noise["pressure_std"],
        seed=noise["seed"],
        integration=integration,
    )


def prepare(
    scenario: Scenario,
    controller: str,
    backend: str = "compiled",
    registry: ControllerRegistry = default_registry,
    diagnosers: DiagnoserRegistry = default_diagnosers,
) -> PreparedRun:
    """Everything `run_closed_loop` does before its timed loop, the loop's compilation included.

    The compiled loop is called once with no sample: that loads its machine code from numba's
    disk cache, or compiles it (and caches it) on the first run on a machine. Calling this once
    in a parent process before handing runs to worker processes makes the workers load the
    cached code instead of compiling the same kernels side by side.
    """
    backend = backend_name(backend)
    if backend == "oracle" and scenario.config["simulation"]["integrator"] != "rk4":
        raise ConfigError(
            f"backend 'oracle' integrates with RK4 only; simulation.integrator = "
            f"{scenario.config['simulation']['integrator']!r} needs backend 'compiled' or 'python'"
        )
    settings, truth, trace, buf, x = loop_parts(scenario)
    law = registry.make(controller, controller_context(scenario, truth, settings))
    diagnoser = compiled_diagnoser(
        scenario.config, DiagnoserContext(scenario.robot, truth.model, settings.period),
        diagnosers)
    compiled = compiled_law(controller, law) if backend == "compiled" else None
    loop, arguments, used = _loop(backend, compiled, law, diagnoser, scenario.robot, truth,
                                  settings, x, trace, buf)
    if used == "compiled":
        jobs = compile_jobs(loop, arguments)
        arguments = _by_handle(arguments)
        compile_side_by_side(loop, arguments, jobs)  # a cold cache: its parts on every core
        # a run of no sample loads its cached machine code: start-up
        loop(arguments[0], by_handle(settings._replace(samples=0)), *arguments[2:])
    return PreparedRun(loop, arguments, used, settings, scenario, truth.plant, truth, x, trace,
                       law, diagnoser)


def controller_context(scenario: Scenario, truth: Truth, settings: LoopSettings
                       ) -> ControllerContext:
    """What a controller of `scenario` is made from: robot, nominal model, reference, period."""
    return ControllerContext(
        scenario.robot, truth.model, scenario.reference, settings.period,
        scenario.config["controller"],
        build_valves(scenario.config, len(scenario.robot.valve_actuators)),
    )


class LoopParts(NamedTuple):
    """What every loop runs on, made from a scenario in this process (`loop_parts`).

    Attributes:
        settings: Timing and noise.
        truth: The compiled plant and nominal model, their workspaces, the reference.
        trace: The record, allocated for the run.
        buf: The loop's per-sample scratch.
        x: The initial state, a copy (advanced in place by the loop) (m,).
    """

    settings: LoopSettings
    truth: Truth
    trace: Trace
    buf: Buffers
    x: np.ndarray


def loop_parts(scenario: Scenario) -> LoopParts:
    """Compile the scenario's plant and model, allocate the record and the scratch.

    Raises:
        ConfigError: If the record would not fit in memory (`check_trace_memory`).
    """
    plant, model = compile_plant(scenario.plant), compile_plant(scenario.model)
    settings = loop_settings(scenario.config)
    n, n_v = scenario.robot.n, len(scenario.robot.valve_actuators)  # joints, valves
    truth = Truth(
        plant, make_workspace(plant), model, make_workspace(model), scenario.reference,
    )
    records = (settings.samples - 1) // settings.record_every + 1
    contacts = contact_count(plant.contacts)
    check_trace_memory(n, records, settings.samples, available_memory(), n_v, contacts)
    trace = allocate_trace(n, records, settings.samples, len(scenario.faults), n_v, contacts)
    buf = make_buffers(n, scenario.initial_state.shape[0], n_v, scenario.robot.supply_sensed)
    return LoopParts(settings, truth, trace, buf, scenario.initial_state.copy())


def _by_handle(arguments: tuple) -> tuple:
    """A compiled loop's arguments with every NamedTuple passed by handle.

    The loop then compiles a pointer for each instead of every field at every inlined use: a
    fraction of the compile time (`hydftc.compiler.handles`, docs/assumptions.md A95).
    """
    return tuple(by_handle(a) if hasattr(a, "_fields") else a for a in arguments)


def backend_name(backend: str) -> str:
    """`backend`, a deprecated name replaced by its new one (with a `DeprecationWarning`).

    Raises:
        ConfigError: If `backend` is neither in `BACKENDS` nor a deprecated name of one.
    """
    if backend in DEPRECATED_BACKENDS:
        new = DEPRECATED_BACKENDS[backend]
        warn_renamed(f"backend {backend!r}", f"backend {new!r}", stacklevel=4)
        return new
    if backend not in BACKENDS:
        raise ConfigError(f"backend {backend!r} is not one of {', '.join(BACKENDS)}")
    return backend


def run_closed_loop(
    scenario: Scenario,
    controller: str,
    backend: str = "compiled",
    registry: ControllerRegistry = default_registry,
    diagnosers: DiagnoserRegistry = default_diagnosers,
) -> SimulationOutput:
    """Run `controller` on `scenario` (`hydftc.simulate` wraps this in a `RunResult`).

    Args:
        scenario: Built scenario (see `build_scenario`).
        controller: Registered controller name.
        backend: "compiled" runs a compiled law inside the compiled loop (falls back to
            "python" for a controller without one); "python" calls `Controller.step` per sample;
            "oracle" does too and integrates the Pinocchio oracle plant in Python (slow;
            "reference" before 0.2.0, deprecated).
        registry: Where controller names are looked up.
        diagnosers: Where the name of ``diagnosis.diagnoser`` is looked up.

    Raises:
        SimulationError: If the state diverges; the message names the quantity, the actuator
            or joint and the time.
    """
    run = prepare(scenario, controller, backend, registry, diagnosers)
    start = time.perf_counter()
    status, index, done = run.loop(*run.arguments)
    wall = time.perf_counter() - start
    robot = run.scenario.robot
    actuators = tuple(a.name for a in robot.valve_actuators)
    cylinders = tuple(a.name for a in robot.all_actuators)
    if status != STATUS_OK:
        message = describe_failure(
            run.plant, status, index, done * run.settings.period, run.x, actuators,
            robot.joint_names, cylinders,
        )
        raise SimulationError(f"{controller}: {message}")
    end_stops = () if run.plant.stop_at_limit else recorded_end_stop_events(
        run.plant, cylinders, run.trace.time, run.trace.position)
    run.trace.contact_force[:] = recorded_contact_forces(run.plant, run.trace.position,
                                                         run.trace.velocity)
    return SimulationOutput(controller, run.scenario.config, run.trace, wall, run.backend,
                            tuple(robot.joint_names), actuators, end_stops,
                            plant_steps(run.settings, run.truth, done))


def plant_steps(settings: LoopSettings, truth: Truth, samples: int) -> tuple[int, int]:
    """(accepted, rejected) plant steps of a run of `samples` controller samples [-]."""
    if settings.integration.method == RK4:
        return samples * settings.substeps, 0
    state = truth.plant_work.step_state
    return int(state[ACCEPTED]), int(state[REJECTED])


__getattr__ = renamed_attributes(__name__, {"simulate": f"{__name__}:run_closed_loop"})
