"""What a diagnoser sees (`Measurements`), what it says (`Alarm`) and what it is (`Diagnoser`).

A diagnoser sees what a controller sees: the measured joint positions q, the measured chamber
pressures P1, P2, the valve commands u, the sample times and the robot's declared model, and
optionally a supply-pressure sensor. It never sees the plant's state, its faults or its
disturbances: `Measurements` has no field for them. It answers with alarms, each naming a fault
type of the catalogue (`hydftc.faults.catalogue`) or "unknown", where it acts, how large it is
in the type's unit, and how well the best fault hypothesis and its runner-up explain the data.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.core.registry import closest_name
from hydftc.core.schema import Field
from hydftc.model.robot import Robot
from hydftc.plant.parameters import PlantParams

#: The fault type of an alarm no registered hypothesis explains.
UNKNOWN = "unknown"


class Measurements(NamedTuple):
    """The only input of a diagnoser: what the controller measured and commanded.

    Attributes:
        time: Sample times (N,) [s], increasing.
        q: Measured joint positions (N, n) [rad] (prismatic joints [m]).
        p1: Measured chamber-1 (cap side) pressures (N, n_v) [Pa], one column per valve.
        p2: Measured chamber-2 (rod side) pressures (N, n_v) [Pa].
        u: Valve commands as applied, after saturation (N, n_v) [V].
        supply_pressure: Measured supply pressure at each valve's supply port (N, n_v) [Pa],
            or None when the machine has no supply-pressure sensor (the HyQ leg and the
            excavator today).
        switch: The controller's own detection flags s of eq. (26) (N, n_v) [0/1], or None
            when the controller runs no detector. A controller output, not a plant signal.
    """

    time: np.ndarray
    q: np.ndarray
    p1: np.ndarray
    p2: np.ndarray
    u: np.ndarray
    supply_pressure: np.ndarray | None = None
    switch: np.ndarray | None = None


def check_measurements(measurements: Measurements, robot: Robot) -> Measurements:
    """`measurements` as float arrays, checked against the robot's joints and valves.

    Raises:
        ConfigError: Naming the first field with a wrong shape, a non-finite value or a time
            axis that does not increase.
    """
    n, n_v = robot.n, len(robot.valve_actuators)
    time = np.asarray(measurements.time, dtype=float)
    if time.ndim != 1 or time.size < 2 or not np.all(np.isfinite(time)) \
            or not np.all(np.diff(time) > 0.0):
        raise ConfigError(f"measurements.time: need an increasing finite (N,) array of at least "
                          f"2 samples [s]; got shape {time.shape}")
    out: dict[str, np.ndarray | None] = {"time": time}
    widths = {"q": n, "p1": n_v, "p2": n_v, "u": n_v, "supply_pressure": n_v, "switch": n_v}
    for name, width in widths.items():
        value = getattr(measurements, name)
        if value is None:
            if name in ("supply_pressure", "switch"):
                out[name] = None
                continue
            raise ConfigError(f"measurements.{name} is missing")
        arr = np.asarray(value, dtype=float)
        if arr.shape != (time.size, width):
            raise ConfigError(f"measurements.{name} has shape {arr.shape}; expected "
                              f"({time.size}, {width}) for {robot.name}'s {width} columns")
        if not np.all(np.isfinite(arr)):
            row = int(np.flatnonzero(~np.all(np.isfinite(arr), axis=1))[0])
            raise ConfigError(f"measurements.{name} is not finite at sample {row} "
                              f"(t = {time[row]:g} s)")
        out[name] = arr
    return Measurements(**out)  # type: ignore[arg-type]


class DiagnoserContext(NamedTuple):
    """What a diagnoser's compiled form is built from (`Diagnoser.compiled`).

    Attributes:
        robot: The robot's declared model.
        model: The controller's nominal plant, compiled (no disturbances, no faults).
        period: Controller sample period T [s]: the diagnoser runs every sample.
    """

    robot: Robot
    model: PlantParams
    period: float


@dataclass(frozen=True)
class Alarm:
    """One verdict of a diagnoser.

    Attributes:
        time: When the verdict was reached [s] (the end of the data window it rests on).
        fault_type: A registered fault type name (`hydftc.faults.fault_types`) or "unknown".
        location: Where: an actuator name ("knee_cylinder"), a chamber ("knee_cylinder cap"),
            a joint sensor ("knee_fe"), a pressure sensor ("knee_cylinder cap") or a supply
            ("supply main"); "" when unknown.
        magnitude: Estimated size in the unit of the type's magnitude field
            (`hydftc.faults.catalogue`; a pressure sensor's "gain" mode: the gain error [-]);
            NaN when unknown.
        explained: Fraction of the residual energy the best hypothesis explains [-] (1: all).
        runner_up: The best hypothesis of another (type, location), "type location".
        runner_up_explained: Fraction the runner-up explains [-].
        mode: The sensor-fault mode of the type ("bias", "gain", "stuck", "noise"), else "".
    """

    time: float
    fault_type: str
    location: str
    magnitude: float
    explained: float
    runner_up: str
    runner_up_explained: float
    mode: str = ""

    @property
    def isolated(self) -> bool:
        """Whether the alarm names a fault type (not "unknown")."""
        return self.fault_type != UNKNOWN


def check_parameters(owner: str, schema: Mapping[str, Field], given: Mapping[str, Any]) \
        -> dict[str, Any]:
    """`given` checked against `schema`, defaults filled in (kinds float, int, bool, str, floats).

    Raises:
        ConfigError: On an unknown key (with the closest valid one), a missing required value,
            a value of the wrong kind or out of its range.
    """
    unknown = sorted(set(given) - set(schema))
    if unknown:
        close = closest_name(unknown[0], list(schema))
        hint = f"; did you mean {close!r}?" if close else ""
        raise ConfigError(f"{owner}: unknown parameter {unknown[0]!r}; parameters: "
                          f"{', '.join(schema) or 'none'}{hint}")
    out: dict[str, Any] = {}
    for key, field in schema.items():
        value = given.get(key, field.default)
        if value is None:
            raise ConfigError(f"{owner}: parameter {key!r} is required ({field.allowed()})")
        out[key] = _checked(f"{owner}.{key}", field, value)
    return out


def _checked(where: str, field: Field, value: Any) -> Any:
    if field.kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(f"{where} = {value!r} must be true or false")
        return value
    if field.kind == "str":
        if not isinstance(value, str) or (field.choices and value not in field.choices):
            raise ConfigError(f"{where} = {value!r} is not allowed; {field.allowed()}")
        return value
    values = [value]
    if field.kind == "floats":
        values = list(value) if isinstance(value, list | tuple | np.ndarray) else [value]
        if field.length is not None and len(values) != field.length:
            raise ConfigError(f"{where} = {value!r} must be a list of {field.length} numbers")
    checked = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int | float | np.floating | np.integer) \
                or (field.kind == "int" and not isinstance(v, int | np.integer)):
            raise ConfigError(f"{where} = {value!r} must be a number {field.allowed()}")
        x = float(v)
        too_low = x <= field.low if field.low_open else x < field.low
        if not math.isfinite(x) or too_low or x > field.high:
            unit = f" {field.unit}" if field.unit else ""
            raise ConfigError(f"{where} = {value!r}{unit} is out of range; allowed "
                              f"{field.allowed()}")
        checked.append(int(v) if field.kind == "int" else x)
    return checked if field.kind == "floats" else checked[0]


class Diagnoser(ABC):
    """A fault diagnoser: measurements in, alarms out.

    Subclasses declare `name`, `description` and their `parameters` (a schema of
    `hydftc.core.schema.Field`s, validated when the diagnoser is built, like a fault type's)
    and implement `diagnose`.

    Attributes:
        robot: The robot's declared model (nominal parameters).
        params: The validated parameters, defaults filled in.
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    parameters: ClassVar[Mapping[str, Field]] = {}

    def __init__(self, robot: Robot, **params: Any) -> None:
        """Check `params` against the class's schema; keep the robot's declared model."""
        self.robot = robot
        self.params = check_parameters(f"diagnoser {self.name or type(self).__name__}",
                                       self.parameters, params)

    @abstractmethod
    def diagnose(self, measurements: Measurements) -> tuple[Alarm, ...]:
        """Alarms over a recorded run, in time order (empty: no fault found)."""

    def compiled(self, context: DiagnoserContext) -> Any:
        """The diagnoser as the compiled loop runs it, every controller sample.

        A NamedTuple registered with `hydftc.compiler.diagnosers.register_diagnoser` (the
        package's diagnosers), a `hydftc.diagnosers.kernel.DiagnoserKernel` (a user's, by
        address), or None: this diagnoser runs on recorded runs only (the default).
        """
        return None
