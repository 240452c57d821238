"""A control law written once as a plain Python function, run compiled or uncompiled.

Declare the law's state and parameters by name and shape, and write its step in the subset of
Python numba compiles::

    import numpy as np
    from hydftc.controllers import law

    @law(state={"previous": "n", "load": "n_v", "started": ()},
         params={"kp": "n", "kd": "n", "kf": "n_v", "filter": ()},
         estimates={"matched": "load"})
    def pd_pressure(t, q, p1, p2, u, state, params, constants):
        ...                      # read params.kp, write state.load[i] and u[i] (n_v,) [V]

A shape is ``"n"`` (joints), ``"n_v"`` (valves), an int, a tuple of those (``("n", 3)``) or ()
(a number: a parameter is then a float, a state a one-element array, ``state.started[0]``).
The step receives t [s], q (n,) [rad], p1, p2 (n_v,) [Pa], u (n_v,) [V] to write in place, the
state and the parameters as NamedTuples of views into one memory and, if it takes an eighth
argument, the `CONSTANTS` hydftc fills in from the run (period, the reference's sinusoid, each
valve's joint and direction). It returns nothing.

The decorated `Law` is a controller factory: register it (``registry.register("pd", Law)``)
or name it on the command line (``--controller my_module:pd_pressure``). Its parameters come
from the config's ``[controller.params]`` table, over the values given in Python
(`Law.with_params`); each is checked against its declared shape on the robot it runs on.

On the compiled backend hydftc wraps the step in a ``cfunc`` of `LAW_SIGNATURE`
(`hydftc.compiler.law_wrappers`) and runs it in the one compiled loop as a `ControllerKernel`:
the same loop, its disk cache, every robot (n_v != n too). On ``--backend python`` the same
function runs uncompiled, on numpy views of the same memory (results equal to rounding). The
state parts named in ``estimates`` are recorded in the record's estimate columns
(``mismatched`` per joint; ``matched``, ``leakage``, ``switch`` per valve: docs/assumptions.md
A180).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np

from hydftc.compiler.law_wrappers import Group, Part, load_wrapper
from hydftc.controllers.base import Controller, ControllerContext, Estimates
from hydftc.controllers.interface import SIZES, Field, Layout
from hydftc.controllers.kernel import ControllerKernel
from hydftc.core.errors import CompiledCodeError, ConfigError
from hydftc.core.registry import closest_name
from hydftc.scenario.reference import sampled

#: What hydftc fills in for a step of eight arguments, in this order (the `constants` argument;
#: docs/assumptions.md A182).
CONSTANTS = (
    Field("period"),  # controller sample period [s]
    Field("offset", ("n",)),  # reference: q_d = offset + amplitude sin(omega t + phase) [rad]
    Field("amplitude", ("n",)),  # [rad]
    Field("omega", ("n",)),  # [rad/s]
    Field("phase", ("n",)),  # [rad]
    Field("valve_joint", ("n_v",)),  # index of each valve's joint, as a float [-]
    Field("valve_direction", ("n_v",)),  # sign of d(valve position)/d(its joint) at offset [-]
)
#: The config table a law's parameters are read from.
PARAMS_KEY = "controller.params"
_CONSTANT_PREFIX = "_"  # the constants' names in the layout, apart from the user's names
_ARGUMENTS = ("t", "q", "p1", "p2", "u", "state", "params")  # a step's first seven arguments


def parse_shape(where: str, spec: Any) -> tuple[int | str, ...]:
    """A declared shape: "n", "n_v", an int, or a tuple of those; () is a number.

    Raises:
        ConfigError: On anything else, naming `where` and what is allowed.
    """
    entries = spec if isinstance(spec, tuple | list) else (spec,)
    for d in entries:
        if not (d in SIZES or (isinstance(d, int) and not isinstance(d, bool) and d > 0)):
            raise ConfigError(f"{where}: shape {spec!r} is not allowed; allowed: 'n', 'n_v', a "
                              "positive int, a tuple of those, or () for a number")
    return tuple(entries)


def _fields(kind: str, declared: Mapping[str, Any], law: str) -> tuple[Field, ...]:
    """`declared` (name -> shape) as `Field`s, each name checked."""
    if not isinstance(declared, Mapping):
        raise ConfigError(f"law {law!r}: {kind} must be a mapping of name -> shape, got "
                          f"{type(declared).__name__}")
    for name in declared:
        if not (isinstance(name, str) and name.isidentifier()) or name.startswith(
                _CONSTANT_PREFIX):
            raise ConfigError(f"law {law!r}: {kind} name {name!r} must be an identifier not "
                              f"starting with {_CONSTANT_PREFIX!r}")
    return tuple(Field(name, parse_shape(f"law {law!r}: {kind}[{name!r}]", shape))
                 for name, shape in declared.items())


@dataclass(frozen=True)
class Law:
    """A step function with its declared state, parameters and estimates (a controller factory).

    Attributes:
        function: The step, ``step(t, q, p1, p2, u, state, params[, constants])``.
        state: The state parts, updated by the step (start at 0).
        params: The parameters, fixed for a run.
        estimates: `Estimates` field -> name of a state part of shape ("n",) or ("n_v",).
        values: Parameter values given in Python (`with_params`); the config's override them.
    """

    function: Callable
    state: tuple[Field, ...]
    params: tuple[Field, ...]
    estimates: Mapping[str, str] = field(default_factory=dict)
    values: Mapping[str, Any] = field(default_factory=dict)
    _compiled: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        """Check the step's arguments and the declaration (names once; estimates of the state)."""
        arguments = list(inspect.signature(self.function).parameters)
        if tuple(arguments[:7]) != _ARGUMENTS or len(arguments) > 8:
            raise ConfigError(
                f"law {self.name!r}: its step takes ({', '.join(arguments)}); allowed: "
                f"({', '.join(_ARGUMENTS)}) and optionally constants"
            )
        if not isinstance(self.estimates, Mapping):
            raise ConfigError(
                f"law {self.name!r}: estimates = {self.estimates!r} must map a recorded column "
                f"({', '.join(Estimates._fields)}) to a state name, e.g. {{'matched': 'load'}}")
        self.layout()  # raises on a repeated name or an estimate that is no state part
        object.__setattr__(self, "estimates", MappingProxyType(dict(self.estimates)))
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))

    @property
    def name(self) -> str:
        """The step's name (in messages and in the generated file's name)."""
        return self.function.__name__

    @property
    def takes_constants(self) -> bool:
        """Whether the step takes the eighth argument, `CONSTANTS`."""
        return len(inspect.signature(self.function).parameters) == 8

    @property
    def order(self) -> tuple[str, ...]:
        """The names of the step's NamedTuple arguments after u, in its argument order."""
        return ("state", "params", "constants") if self.takes_constants else ("state", "params")

    def _constants(self) -> tuple[Field, ...]:
        """The constants' fields in the layout (prefixed apart from the user's names)."""
        if not self.takes_constants:
            return ()
        return tuple(Field(_CONSTANT_PREFIX + f.name, f.shape) for f in CONSTANTS)

    def layout(self) -> Layout:
        """The memory: parameters, then constants, then state (`Layout` checks the names)."""
        try:
            return Layout(params=(*self.params, *self._constants()), state=self.state,
                          estimates=self.estimates)
        except ConfigError as err:
            raise ConfigError(f"law {self.name!r}: {err}") from None

    def with_params(self, **values: Any) -> Law:
        """This law with parameter values given in Python (the config's still override them)."""
        return replace(self, values={**self.values, **values}, _compiled={})

    def __call__(self, context: ControllerContext) -> LawController:
        """The controller running this law in `context` (the registry calls a factory so)."""
        return LawController(self, context)

    def groups(self) -> tuple[Group, ...]:
        """The step's NamedTuple arguments in memory order (`hydftc.compiler.law_wrappers`)."""
        groups = [Group("params", tuple(Part(f.name, f.shape) for f in self.params), False)]
        if self.takes_constants:
            groups.append(Group("constants", tuple(Part(f.name, f.shape) for f in CONSTANTS),
                                False))
        groups.append(Group("state", tuple(Part(f.name, f.shape) for f in self.state), True))
        return tuple(groups)

    def kernel(self) -> Any:
        """The step wrapped into a cfunc of `LAW_SIGNATURE`, compiled once per `Law`.

        Raises:
            CompiledCodeError: If numba cannot compile the step: one line with its file, line
                and numba's reason, and that ``--backend python`` runs it uncompiled.
        """
        if "kernel" not in self._compiled:
            try:
                self._compiled["kernel"] = load_wrapper(self.name, self.function, self.groups(),
                                                        self.order)
            except CompiledCodeError as err:
                raise CompiledCodeError(f"law {self.name!r} cannot be compiled: {err}; --backend "
                                        "python runs it uncompiled") from None
        return self._compiled["kernel"]


def law(
    *, state: Mapping[str, Any] | None = None, params: Mapping[str, Any] | None = None,
    estimates: Mapping[str, str] | None = None,
) -> Callable[[Callable], Law]:
    """Declare a step function's state, parameters and estimates (see the module docstring).

    Args:
        state: Name -> shape of each state part (updated in place by the step; start at 0).
        params: Name -> shape of each parameter (values from the config or `Law.with_params`).
        estimates: Recorded column (``mismatched`` (n,); ``matched``, ``leakage``, ``switch``
            (n_v,)) -> name of the state part recorded in it.

    Raises:
        ConfigError: A name that is not an identifier or repeats, a shape not allowed, an
            estimate that names no state part of the column's kind, a step whose arguments are
            not (t, q, p1, p2, u, state, params[, constants]).
    """
    def declare(function: Callable) -> Law:
        name = getattr(function, "__name__", repr(function))
        return Law(function, _fields("state", state or {}, name),
                   _fields("params", params or {}, name), estimates or {})

    return declare


class Sized(NamedTuple):
    """A robot's sizes and where a law runs on it, for messages."""

    n: int
    n_v: int
    where: str


def parameter_values(law: Law, settings: Mapping[str, Any], sized: Sized) -> dict[str, Any]:
    """Every declared parameter's value, checked against its shape on the robot.

    Config values (``[controller.params]`` in `settings`) override those given in Python.

    Raises:
        ConfigError: A name the law does not declare (with the closest declared one), a
            parameter without a value, or a value of another shape (naming the declared one).
    """
    values = {**law.values, **settings.get("params", {})}
    declared = {f.name: f for f in law.params}
    for name in values:
        if name not in declared:
            close = closest_name(name, list(declared))
            hint = f"; did you mean {close!r}?" if close else ""
            raise ConfigError(f"{PARAMS_KEY}.{name}: law {law.name!r} has no parameter "
                              f"{name!r}; declared: {', '.join(declared) or 'none'}{hint}")
    checked = {}
    for name, f in declared.items():
        if name not in values:
            raise ConfigError(f"{PARAMS_KEY}.{name}: law {law.name!r} needs a value of shape "
                              f"{f.shape} = {f.sized(sized.n, sized.n_v)} on {sized.where}; give "
                              f"it in [controller.params] or with {law.name}.with_params()")
        checked[name] = _shaped(law, f, values[name], sized)
    return checked


def _shaped(law: Law, f: Field, value: Any, sized: Sized) -> np.ndarray:
    """`value` broadcast to `f`'s shape on the robot, or a one-line error."""
    shape = f.sized(sized.n, sized.n_v)
    try:
        array = np.asarray(value, dtype=float)
        return np.broadcast_to(array, shape).copy()
    except (TypeError, ValueError):
        raise ConfigError(
            f"{PARAMS_KEY}.{f.name} = {value!r} (shape {np.shape(value)}) does not fit law "
            f"{law.name!r}'s shape {f.shape} = {shape} on {sized.where}; allowed: a number or "
            f"an array of shape {shape}"
        ) from None


def single_sinusoid(reference: Any, law: str) -> tuple[np.ndarray, ...]:
    """(offset, amplitude, omega, phase), each (n,), of a reference that is one sinusoid.

    Raises:
        ConfigError: If the reference has several sinusoid terms or a polynomial part (a
            multisine, waypoints, a table): the `CONSTANTS` describe one sinusoid only.
    """
    amplitude = np.asarray(reference.amplitude, dtype=float).reshape(reference.offset.shape[0], -1)
    if amplitude.shape[1] != 1 or reference.breaks.shape[0] >= 2:
        raise ConfigError(
            f"law {law!r} reads the reference from its constants, which describe one sinusoid "
            f"per joint; this run's reference is not one (reference.kind); allowed: kind = "
            f"'sinusoid', or a law without the constants argument"
        )
    column = [np.asarray(getattr(reference, f), dtype=float).reshape(amplitude.shape)[:, 0]
              for f in ("amplitude", "omega", "phase")]
    return (np.asarray(reference.offset, dtype=float), *column)


def constant_values(context: ControllerContext, law: str = "law") -> dict[str, Any]:
    """The `CONSTANTS` of a run, keyed by their names in the layout.

    Raises:
        ConfigError: If the run's reference is not one sinusoid per joint (`single_sinusoid`).
    """
    robot = context.robot
    offset, amplitude, omega, phase = single_sinusoid(context.reference, law)
    joints = [a.joint_index for a in robot.valve_actuators]
    jacobian = robot.valve_jacobian(offset)  # (n_v, n)
    values = {
        "period": context.period, "offset": offset, "amplitude": amplitude,
        "omega": omega, "phase": phase, "valve_joint": joints,
        "valve_direction": np.sign(jacobian[np.arange(len(joints)), joints]),
    }
    return {_CONSTANT_PREFIX + name: value for name, value in values.items()}


class LawController(Controller):
    """A `Law` on one run: its memory, the Python step and the compiled kernel.

    Raises:
        ConfigError: On a parameter of the wrong name or shape (`parameter_values`), or a step
            that does not write each of the n_v commands (`check_commands`).
    """

    def __init__(self, law: Law, context: ControllerContext) -> None:
        robot = context.robot
        self.law = law
        self.sized = Sized(robot.n, len(robot.valve_actuators), f"robot '{robot.name}'")
        self.layout = law.layout()
        values = parameter_values(law, context.settings, self.sized)
        if law.takes_constants:
            values.update(constant_values(context, law.name))
        self.initial = self.layout.allocate(self.sized.n, self.sized.n_v, **values)
        self.reset()
        pressures = np.array([0.5 * (a.supply_pressure + a.return_pressure)
                              for a in robot.valve_actuators])  # (n_v,) [Pa]
        q = sampled(context.reference, np.zeros(1))[0][0]  # (n,) q_d(0) [rad]
        self.step(0.0, q, pressures, pressures.copy())  # one sample on a copy: a wrong u fails here
        self.reset()

    def reset(self) -> None:
        """Memory back to its initial values (state 0, parameters, constants)."""
        self.memory = self.initial.copy()
        self._arguments = _views(self.law, self.layout, self.memory, self.sized)
        self._estimates = self.layout.recorded(self.memory, self.sized.n, self.sized.n_v)

    def step(self, t: float, q: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
        """The step run uncompiled on the memory's views; returns u (n_v,) [V]."""
        u = np.full(self.sized.n_v, np.nan)
        self.law.function(t, q, p1, p2, u, *self._arguments)
        check_commands(self.law, u, self.sized)
        return u

    def estimates(self) -> Estimates:
        """The declared state parts (views of the memory), NaN for the other columns."""
        return self._estimates

    def compiled(self) -> ControllerKernel:
        """The wrapped step on this memory, for the compiled loop."""
        return ControllerKernel(self.law.kernel(), self.memory, self.layout)


def check_commands(law: Law, u: np.ndarray, sized: Sized) -> None:
    """Raise if the step left a command unwritten (u starts as NaN; docs/assumptions.md A181).

    Raises:
        ConfigError: Naming how many of the n_v commands it wrote.
    """
    written = int(np.count_nonzero(~np.isnan(u)))
    if written != u.shape[0]:
        raise ConfigError(
            f"law {law.name!r} wrote {written} of the {u.shape[0]} commands u on {sized.where} "
            f"(n = {sized.n} joints, n_v = {sized.n_v} valves); it must write u[0] .. "
            f"u[{u.shape[0] - 1}] (one per valve) in place at every sample"
        )


def _views(law: Law, layout: Layout, memory: np.ndarray, sized: Sized) -> tuple:
    """The step's NamedTuple arguments after u, as views of `memory` (its argument order)."""
    groups = {}
    for group in law.groups():
        cls = NamedTuple(group.name.title(), [(p.name, Any) for p in group.parts])  # type: ignore[misc]
        prefix = _CONSTANT_PREFIX if group.name == "constants" else ""
        items: list[Any] = []
        for part in group.parts:
            shape = Field(part.name, part.shape).sized(sized.n, sized.n_v)
            start = layout.offset(prefix + part.name, sized.n, sized.n_v)
            view = memory[start:start + math.prod(shape)]
            if shape:
                items.append(view.reshape(shape))
            else:  # a number: a state's one-element view (writable), a parameter's float
                items.append(view if group.writable else float(view[0]))
        groups[group.name] = cls(*items)
    return tuple(groups[name] for name in law.order)
