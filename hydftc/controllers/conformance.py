"""Conformance checker: what every registered controller must do before it may be simulated.

`check_controller(name, context)` builds the controller through the registry and feeds it a short,
seeded sequence of plausible measurements (the reference trajectory with the chamber pressures
that hold gravity, plus small perturbations). It raises `ConformanceError` naming the controller
and the broken rule if

- the factory does not return a `Controller`;
- `step` does not return a finite float array of shape (n,);
- `reset()` does not restore the first output for identical inputs;
- `estimates()` is neither None nor an `Estimates` of four float arrays of shape (n,);
- a controller with a compiled law (`compiled()` is not None) gives different outputs when its
  kernel is driven directly (a `ControllerKernel` through `call_kernel`; the built-in law on
  the `BacksteppingLaw` it exposes, compiled and as plain Python; another law registered with
  `hydftc.compiler.laws` through its registered step) than through `step`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hydftc.compiler.laws import registered
from hydftc.controllers.backstepping import BacksteppingLaw, backstepping_step
from hydftc.controllers.base import Controller, ControllerContext, Estimates
from hydftc.controllers.kernel import ControllerKernel, call_kernel, compiled_law
from hydftc.controllers.registry import ControllerRegistry
from hydftc.controllers.registry import registry as default_registry
from hydftc.core.errors import HydftcError
from hydftc.scenario.reference import reference_at

SAMPLES = 20  # controller samples fed to every check [-]
COMPILED_SAMPLES = 5  # samples compared between the compiled and Python paths [-]
POSITION_JITTER = 1e-3  # perturbation of the measured positions [rad]
PRESSURE_JITTER = 1e5  # perturbation of the measured pressures [Pa]
SEED = 0  # seed of the perturbations


class ConformanceError(HydftcError, AssertionError):
    """A controller breaks the contract of `hydftc.controllers.Controller`."""


Measurements = list[tuple[float, np.ndarray, np.ndarray, np.ndarray]]


def sample_measurements(context: ControllerContext, samples: int = SAMPLES) -> Measurements:
    """A seeded sequence of plausible (t, q, P1, P2) samples.

    q follows the reference; P2 sits at mid-range and P1 balances gravity through J_a
    (clipped to [Pr, Ps]); both are perturbed by small seeded noise.

    Args:
        context: The controller's context (robot, reference, period).
        samples: Number of samples.

    Returns:
        [(t [s], q (n,) [rad], P1 (n,) [Pa], P2 (n,) [Pa]), ...].
    """
    robot = context.robot
    act = context.model.actuators
    n = robot.n
    rng = np.random.default_rng(SEED)
    qd, qd_dot, qd_ddot = np.zeros(n), np.zeros(n), np.zeros(n)
    out: Measurements = []
    for k in range(samples):
        t = k * context.period
        reference_at(context.reference, t, qd, qd_dot, qd_ddot)
        force = np.linalg.solve(robot.valve_jacobian(qd).T, robot.gravity(qd))  # (n,) [N]
        p2 = 0.5 * (act.supply_pressure + act.return_pressure)
        p1 = np.clip((force + act.area_rod * p2) / act.area_cap, act.return_pressure,
                     act.supply_pressure)
        out.append((
            t,
            qd + rng.normal(0.0, POSITION_JITTER, n),
            p1 + rng.normal(0.0, PRESSURE_JITTER, n),
            p2 + rng.normal(0.0, PRESSURE_JITTER, n),
        ))
    return out


def _run(name: str, controller: Controller, data: Measurements, n: int) -> list[np.ndarray]:
    outputs = []
    for k, (t, q, p1, p2) in enumerate(data):
        u = controller.step(t, q.copy(), p1.copy(), p2.copy())
        _check_output(name, k, t, u, n)
        _check_estimates(name, k, controller.estimates(), n)
        outputs.append(np.array(u, dtype=float))
    return outputs


def _check_output(name: str, k: int, t: float, u: object, n: int) -> None:
    where = f"controller {name!r}: step at sample {k} (t = {t:.6g} s)"
    if not isinstance(u, np.ndarray):
        raise ConformanceError(f"{where} returned {type(u).__name__}, not a numpy array")
    if u.shape != (n,):
        raise ConformanceError(f"{where} returned shape {u.shape}; expected ({n},)")
    if u.dtype.kind != "f":
        raise ConformanceError(f"{where} returned dtype {u.dtype}; expected a float array")
    if not np.all(np.isfinite(u)):
        raise ConformanceError(f"{where} returned a non-finite command {u.tolist()}")


def _check_estimates(name: str, k: int, est: object, n: int) -> None:
    if est is None:
        return
    when = f"after sample {k}" if k >= 0 else "before the first sample"
    where = f"controller {name!r}: estimates() {when}"
    if not isinstance(est, Estimates):
        raise ConformanceError(
            f"{where} returned {type(est).__name__}; expected None or "
            "hydftc.controllers.Estimates"
        )
    for field, value in zip(Estimates._fields, est, strict=True):
        if not isinstance(value, np.ndarray) or value.shape != (n,) or value.dtype.kind != "f":
            shape = getattr(value, "shape", None)
            raise ConformanceError(
                f"{where}: field {field!r} is {type(value).__name__} of shape {shape}; "
                f"expected a float array of shape ({n},) (NaN where there is no estimate)"
            )
    switch = est.switch[np.isfinite(est.switch)]
    if not np.all((switch == 0.0) | (switch == 1.0)):
        raise ConformanceError(f"{where}: switch {est.switch.tolist()} is not 0/1 (or NaN)")


def _compare(name: str, path: str, reference: list[np.ndarray], other: list[np.ndarray]) -> None:
    for k, (a, b) in enumerate(zip(reference, other, strict=True)):
        if not np.array_equal(a, b):
            raise ConformanceError(
                f"controller {name!r}: the {path} gives {b.tolist()} at sample {k}, "
                f"step() gives {a.tolist()}"
            )


def _check_compiled(
    name: str, factory, context: ControllerContext, data: Measurements,
    outputs: list[np.ndarray], n: int,
) -> None:
    kernel = compiled_law(name, factory(context))
    if isinstance(kernel, ControllerKernel):
        results = [call_kernel(kernel.step, kernel.memory, t, q, p1, p2)
                   for t, q, p1, p2 in data[:COMPILED_SAMPLES]]
        _compare(name, "ControllerKernel of compiled()", outputs[:COMPILED_SAMPLES], results)
        return
    for path, step in _law_paths(kernel):
        law = compiled_law(name, factory(context))
        if type(law) is not type(kernel):
            raise ConformanceError(f"controller {name!r}: compiled() changed kind between calls")
        results = []
        for t, q, p1, p2 in data[:COMPILED_SAMPLES]:
            u = np.zeros(n)
            step(law, float(t), q.copy(), p1.copy(), p2.copy(), u)
            results.append(u)
        _compare(name, path, outputs[:COMPILED_SAMPLES], results)


def _law_paths(law) -> tuple[tuple[str, Callable[..., None]], ...]:
    """How a registered law is driven from Python: (path, step(law, t, q, p1, p2, u))."""
    if isinstance(law, BacksteppingLaw):  # its kernel, compiled and as plain Python
        return (
            ("compiled kernel on compiled()",
             lambda law, *sample: backstepping_step(*law, *sample)),
            ("Python kernel (py_func) on compiled()",
             lambda law, *sample: backstepping_step.py_func(*law, *sample)),
        )
    found = registered(law)
    assert found is not None  # compiled_law returns registered laws only
    return (("registered step on compiled()",
             lambda law, *sample: found.step(*law, *sample)),)


def check_controller(
    name: str, context: ControllerContext, registry: ControllerRegistry = default_registry
) -> None:
    """Check that the controller registered as `name` honours the `Controller` contract.

    Args:
        name: Registered controller name.
        context: What the factory is given (robot, nominal model, reference, period, settings).
        registry: Where `name` is looked up.

    Raises:
        ConformanceError: The first rule broken, naming the controller, the rule and the sample.
        RegistryError: If `name` is not registered or cannot be imported.
        ConfigError: If `compiled()` returns something the compiled loop cannot run
            (see `compiled_law`).
    """
    factory = registry.factory(name)
    controller = factory(context)
    if not isinstance(controller, Controller):
        raise ConformanceError(
            f"controller {name!r}: factory returned {type(controller).__name__}, "
            "not a hydftc.controllers.Controller"
        )
    n = context.robot.n
    data = sample_measurements(context)
    _check_estimates(name, -1, controller.estimates(), n)
    outputs = _run(name, controller, data, n)
    controller.reset()
    again = _run(name, controller, data[:1], n)
    if not np.array_equal(again[0], outputs[0]):
        raise ConformanceError(
            f"controller {name!r}: after reset() the first output is {again[0].tolist()}, "
            f"before it was {outputs[0].tolist()} for identical inputs"
        )
    if controller.compiled() is not None:
        _check_compiled(name, factory, context, data, outputs, n)
