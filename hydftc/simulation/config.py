"""Scenario configuration: TOML files validated against a schema, resolved with defaults.

Every field has a type, a unit and an allowed range. Unknown keys are rejected with the nearest
valid name; a value out of range is named with its unit and the allowed range. The resolved
configuration (a plain, JSON-serialisable dict with every default filled in) is stored with each
result, so any result can be re-run.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hydftc.actuators.cavitation import AIR_FRACTION, CAVITATION_BAND, VAPOUR_PRESSURE
from hydftc.actuators.supply import SUPPLY_MODELS
from hydftc.actuators.valve import (
    CONTROLLER_VALVE_MODELS,
    DEFAULT_DAMPING_RATIO,
    DEFAULT_NATURAL_FREQUENCY,
    VALVE_MODELS,
)
from hydftc.core.errors import ConfigError, HydftcError, RegistryError
from hydftc.core.resources import CONFIGS, resolve
from hydftc.core.schema import INF, Field, nonnegative, per_joint, positive
from hydftc.faults import DEFAULT_TYPE, fault_types, upgraded_entry
from hydftc.plant.integrator import INTEGRATORS
from hydftc.scenario.contact import CONTACT_KINDS, check_contact_frames, contact_kinds
from hydftc.scenario.reference import Reference, repeat_time, sampled
from hydftc.scenario.reference_kinds import DEFAULT_KIND, reference_kinds

#: Deepest nesting of tables and arrays accepted in a TOML file (the schema needs 4; the margin
#: keeps every recursive step far below Python's recursion limit of 1000).
MAX_DEPTH = 32
#: Most reference samples (times) checked against the joint limits (8 MB of float64 per joint).
REFERENCE_CHECK_POINTS = 1_000_000
# One part of a dotted key: a name and optional list indices, e.g. "faults[0]".
_KEY_PART = re.compile(r"(?P<name>[A-Za-z_][A-Za-z0-9_\-]*)(?P<indices>(?:\[\d+\])*)")


@dataclass(frozen=True)
class Tagged:
    """A table whose schema depends on the value of one of its keys (a fault's ``type``).

    Attributes:
        key: The key naming the variant.
        default: Its value when absent.
        schemas: The registry answering ``schema(name)`` (raises `RegistryError` on a miss).
        upgrade: Rewrites an entry of an older form before validation.
    """

    key: str
    default: str
    schemas: Any
    upgrade: Any = None

    def all_fields(self) -> dict[str, Any]:
        """Every key any variant has, with its schema (to check a dotted key of a sweep).

        The registry's own `all_fields` where it has one (the fault types add an older alias).
        """
        own = getattr(self.schemas, "all_fields", None)
        if own is not None:
            return dict(own())
        fields: dict[str, Any] = {}
        for name in self.schemas.names():
            fields.update({k: v for k, v in self.schemas.schema(name).items() if k not in fields})
        fields.setdefault(self.key, Field("str", self.default))
        return fields


FAULT_SCHEMA = Tagged("type", DEFAULT_TYPE, fault_types, upgraded_entry)
#: One `[[contact]]` entry: its fields depend on its kind (`hydftc.scenario.contact`).
CONTACT_SCHEMA = Tagged("kind", CONTACT_KINDS[0], contact_kinds)
#: ``[reference]``: its ``kind`` selects the schema (`hydftc.scenario.reference_kinds`).
REFERENCE_SCHEMA = Tagged("kind", DEFAULT_KIND, reference_kinds)

DIFFERENTIATOR_SCHEMA: dict[str, Field] = {
    "order": Field("int", 2, "", 1, 2),
    "lipschitz": Field("floats", None, "unit/s^(order+1)", 0.0, INF, low_open=True),
}

SCHEMA: dict[str, Any] = {
    "robot": {"urdf": Field("path")},
    "simulation": {
        "duration": positive("s", high=1e5),
        "controller_period": positive("s", 2e-4, high=0.1),
        # RK4's step (bs3 chooses its own): one step per 0.2 ms sample, docs/convergence.md, A56
        "plant_step": positive("s", 2e-4, high=0.01),
        "integrator": Field("str", "rk4", choices=INTEGRATORS),
        "rtol": Field("float", 1e-6, "- (relative)", 1e-12, 0.1),  # bs3 only
        "atol": Field("float", 1e-6, "- (of 1 rad, 1 rad/s, P_s)", 1e-15, 0.1),  # bs3 only
        "record_period": positive("s", 1e-3, high=10.0),
        "orifice_transition": positive("Pa", 1e4, high=1e6),
        "pressure_tolerance": positive("Pa", 4e6),
        # the true plant's cavitation (hydftc.actuators.cavitation, docs/assumptions.md A150-A153,
        # A158: false is the paper's chambers, which go below zero absolute)
        "cavitation": Field("bool", True),
        "vapour_pressure": positive("Pa", VAPOUR_PRESSURE, high=1e5),
        "cavitation_band": positive("Pa", CAVITATION_BAND, high=1e6),
        "air_fraction": Field("float", AIR_FRACTION, "- (volume at 101325 Pa)", 0.0, 0.1),
        "initial_velocity": Field("str", "reference", choices=("reference", "rest")),
        "on_limit": Field("str", "stop", choices=("stop", "continue")),
    },
    "reference": REFERENCE_SCHEMA,
    "disturbances": {
        "joint_friction": Field("bool", True),
        "actuator_friction": Field("bool", True),
        "joint_velocity_scale": positive("rad/s", 1.0),
        "actuator_velocity_scale": positive("m/s", 1.0),
        "external_force": Field("floats", [0.0, 0.0, 0.0], "N", length=3),
        "external_force_profile": Field(
            "str", "exponential", choices=("none", "step", "ramp", "exponential")
        ),
        "external_force_onset": nonnegative("s", 0.0),
        "external_force_rate": positive("1/s", 1.0),
        "matched": {
            "interpretation": Field(
                "str", "pressure_rate", choices=("pressure_rate", "force_rate")
            ),
            "amplitudes": Field("floats", [], "Pa/s or N/s"),
            "periods": Field("floats", [], "s", 0.0, INF, low_open=True),
        },
    },
    "faults": [FAULT_SCHEMA],
    "contact": [CONTACT_SCHEMA],
    "valve": {  # the true plant's valves (hydftc.actuators.valve); controller.valve_model = "lag"
        # makes them the controller's nominal spool too (hydftc.controllers.spool)
        "model": Field("str", "ideal", choices=VALVE_MODELS),
        "natural_frequency": Field("floats", DEFAULT_NATURAL_FREQUENCY, "rad/s", 0.0, 1e5,
                                   low_open=True),
        "damping_ratio": Field("floats", DEFAULT_DAMPING_RATIO, "", 0.0, 10.0, low_open=True),
        "deadband": Field("floats", 0.0, "V", 0.0, 1e3),
    },
    "supply": {  # the true plant's supply (hydftc.actuators.supply, docs/assumptions.md A154-A157)
        "model": Field("str", "ideal", choices=SUPPLY_MODELS),
        # with model = "pump" (0: not given; these four and line_volume must then be > 0)
        "pump_displacement": nonnegative("m^3/rad", 0.0, high=1.0),
        "pump_speed": nonnegative("rad/s", 0.0, high=1e4),
        "relief_pressure": nonnegative("Pa", 0.0, high=1e9),
        "relief_gain": nonnegative("m^3/(s Pa)", 0.0, high=1.0),
        "line_volume": nonnegative("m^3", 0.0, high=10.0),
        "accumulator_volume": nonnegative("m^3", 0.0, high=10.0),  # 0: no accumulator
        "accumulator_precharge": nonnegative("Pa", 0.0, high=1e9),
        "polytropic_exponent": Field("float", 1.4, "-", 1.0, 1.67),
    },
    "mismatch": {
        "mass_scale": Field("floats", 1.0, "", 0.0, 10.0, low_open=True),
        "bulk_modulus_scale": positive("", 1.0, high=10.0),
        "valve_gain_scale": positive("", 1.0, high=10.0),
    },
    "controller": {
        "k1": positive("1/s", 70.0),
        "k2": positive("1/s", 70.0),
        "k3": positive("1/s", 70.0),
        "mismatched_bandwidth": positive("1/s", 150.0),
        "matched_bandwidth": positive("1/s", 100.0),
        "identifier_gain": Field("floats", 1e-28, "m^6/(N^2 Pa s)", 0.0, INF, low_open=True),
        "leakage_max": positive("m^3/(s sqrt(Pa))", 1e-6),
        "detection_threshold": Field(  # per actuator: N/s (cylinder), N m/s (rotary)
            "floats", 2e4, "N/s or N m/s", 0.0, INF, low_open=True
        ),
        "detection_ignore_until": nonnegative("s", 5.0),
        "detection_hold_time": nonnegative("s", 0.0),
        "min_authority": positive("N/(s V)", 1e3),
        "valve_model": Field("str", "static", choices=CONTROLLER_VALVE_MODELS),
        "rate_differentiator": DIFFERENTIATOR_SCHEMA,
        "force_differentiator": DIFFERENTIATOR_SCHEMA,
        "alpha2_differentiator": DIFFERENTIATOR_SCHEMA,
        # a `hydftc.controllers.law.Law`'s parameters: names and shapes checked by the law
        "params": Field("table", {}),
    },
    "diagnosis": {
        # a name of hydftc.diagnosers.registry, checked when the run is prepared
        "diagnoser": Field("str", "leakage_only"),
    },
    "noise": {
        "position_std": nonnegative("rad", 0.0),
        "pressure_std": nonnegative("Pa", 0.0),
        "seed": Field("int", 0, "", 0, 2**32 - 1),
    },
    "metrics": {
        "healthy_window": Field("floats", None, "s", 0.0, length=2),
        "faulty_window": Field("floats", None, "s", 0.0, length=2),
        "transient_window": positive("s", 5.0),
    },
}


def _suggest(key: str, valid: list[str]) -> str:
    close = difflib.get_close_matches(key, valid, n=1, cutoff=0.5)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"valid keys: {', '.join(valid)}{hint}"


def _check_number(where: str, field: Field, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where} = {value!r} must be a number {field.allowed()}")
    x = float(value)
    too_low = x <= field.low if field.low_open else x < field.low
    if not math.isfinite(x) or too_low or x > field.high:
        unit = f" {field.unit}" if field.unit else ""
        raise ConfigError(f"{where} = {value!r}{unit} is out of range; allowed {field.allowed()}")
    return x


def _check_value(where: str, field: Field, value: Any, base: Path) -> Any:
    kind = field.kind
    if kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(f"{where} = {value!r} must be true or false")
        return value
    if kind == "str":
        if not isinstance(value, str) or (field.choices and value not in field.choices):
            raise ConfigError(f"{where} = {value!r} is not allowed; {field.allowed()}")
        return value
    if kind == "path":
        if not isinstance(value, str) or "\x00" in value:
            raise ConfigError(f"{where} = {value!r} must be a path string (no NUL character)")
        return str((base / value).resolve())
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} = {value!r} must be an integer {field.allowed()}")
        return int(_check_number(where, field, value))
    if kind == "float":
        return _check_number(where, field, value)
    if kind == "table":
        return _check_table(where, value)
    values = value if isinstance(value, list) else [value]
    if field.length is not None and (not isinstance(value, list) or len(values) != field.length):
        raise ConfigError(f"{where} = {value!r} must be a list of {field.length} numbers")
    checked = [_check_number(f"{where}[{i}]", field, v) for i, v in enumerate(values)]
    return checked if isinstance(value, list) else checked[0]


def _check_table(where: str, value: Any) -> dict:
    """A table of name -> number or (nested) array of numbers.

    What the names mean is checked by whoever reads the table (a law's declared parameters).
    """
    if not isinstance(value, Mapping):
        raise ConfigError(f"{where} must be a table of name = number or array of numbers")
    checked = {}
    for name, item in value.items():
        try:
            array = np.asarray(item, dtype=float)
        except (TypeError, ValueError):
            array = np.array([np.nan])
        if (not str(name).isidentifier() or isinstance(item, bool) or array.dtype != float
                or not np.all(np.isfinite(array))):
            raise ConfigError(f"{where}.{name} = {item!r} must be a finite number or an array "
                              "of finite numbers, under an identifier")
        checked[str(name)] = copy.deepcopy(item)
    return checked


def _resolve(where: str, schema: Any, data: Any, base: Path) -> Any:
    if isinstance(schema, Field):
        return _check_value(where, schema, data, base)
    if isinstance(schema, Tagged):
        return _resolve_tagged(where, schema, data, base)
    if isinstance(schema, list):
        if not isinstance(data, list):
            raise ConfigError(f"{where} must be an array of tables ([[{where}]])")
        return [_resolve(f"{where}[{i}]", schema[0], item, base) for i, item in enumerate(data)]
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where} must be a table")
    unknown = [k for k in data if k not in schema]
    if unknown:
        key = f"{where}.{unknown[0]}" if where else unknown[0]
        raise ConfigError(f"unknown key {key}; " + _suggest(unknown[0], list(schema)))
    resolved = {}
    for key, sub in schema.items():
        path = f"{where}.{key}" if where else key
        if key in data:
            resolved[key] = _resolve(path, sub, data[key], base)
        elif isinstance(sub, Field):
            if sub.default is None:
                raise ConfigError(f"missing required key {path} ({sub.allowed()})")
            resolved[key] = copy.deepcopy(sub.default)
        elif isinstance(sub, list):
            resolved[key] = []
        else:
            resolved[key] = _resolve(path, sub, {}, base)
    return resolved


def resolve_table(where: str, schema: Mapping[str, Any], data: Any, base: Path) -> dict:
    """Validate one table of a file against a schema of `Field`s, as the scenario's are.

    Args:
        where: Dotted key of the table, for messages ("task"; "" for a whole file).
        schema: Key -> `Field` (or a nested schema).
        data: The parsed table.
        base: Directory that relative paths are resolved against.

    Raises:
        ConfigError: On an unknown key (with the nearest valid one), a wrong type, a missing
            required key or a value out of range.
    """
    return _resolve(where, schema, data, base)


def _resolve_tagged(where: str, schema: Tagged, data: Any, base: Path) -> dict:
    """A table validated against the schema its ``schema.key`` names."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where} must be a table")
    if schema.upgrade is not None:
        data = schema.upgrade(data)
    name = data.get(schema.key, schema.default)
    try:
        variant = schema.schemas.schema(name)
    except RegistryError as err:
        raise ConfigError(f"{where}.{schema.key}: {err}") from None
    return _resolve(where, variant, {schema.key: name, **data}, base)


def resolve_config(data: Mapping[str, Any], base: Path, source: str = "<config>") -> dict:
    """Validate a configuration mapping and fill in every default.

    Args:
        data: The parsed TOML (or an equivalent dict).
        base: Directory that relative paths are resolved against.
        source: Name used in error messages (usually the file name).

    Raises:
        ConfigError: On an unknown key, a wrong type, a missing required key or a value out of
            range; the message starts with `source`.
    """
    try:
        resolved = _resolve("", SCHEMA, data, base)
        _check_windows(resolved)
    except ConfigError as err:
        raise ConfigError(f"{source}: {err}") from None
    return resolved


def resolve_faults(entries: list, source: str = "<faults>") -> list[dict]:
    """A ``faults`` list validated and filled in as `resolve_config` does it.

    For a run whose faults change and whose metric windows are not used (the episodes of
    `hydftc.envs`): the windows are not checked against the onsets.

    Raises:
        ConfigError: As `resolve_config`, for the entries; the message starts with `source`.
    """
    try:
        return _resolve("faults", SCHEMA["faults"], entries, Path("."))
    except ConfigError as err:
        raise ConfigError(f"{source}: {err}") from None


def _check_windows(resolved: dict) -> None:
    sim = resolved["simulation"]
    if sim["plant_step"] > sim["controller_period"]:
        raise ConfigError(
            f"simulation.plant_step = {sim['plant_step']} s must not exceed "
            f"simulation.controller_period = {sim['controller_period']} s"
        )
    for ratio, num, den in (("plant steps per controller period", "controller_period",
                             "plant_step"),
                            ("controller samples", "duration", "controller_period")):
        if not math.isfinite(sim[num] / sim[den]):
            raise ConfigError(
                f"simulation.{den} = {sim[den]} s gives simulation.{num} / simulation.{den} = "
                f"inf {ratio}; use a step of a physical size"
            )
    for name in ("healthy_window", "faulty_window"):
        start, end = resolved["metrics"][name]
        if not start < end <= sim["duration"]:
            raise ConfigError(
                f"metrics.{name} = [{start}, {end}] s must satisfy start < end <= "
                f"simulation.duration = {sim['duration']} s"
            )
    _check_healthy_window(resolved)


def _check_healthy_window(resolved: dict) -> None:
    """The healthy window [start, end) must not contain a fault onset (start <= onset < end).

    Its statistics would mix healthy and faulty samples. A fault of magnitude 0 (other than a
    stuck-at sensor) is no fault (sweeps use it as the healthy case) and is ignored; a fault
    before the window (e.g. from t = 0, where no healthy interval exists) is allowed
    (docs/assumptions.md).
    """
    start, end = resolved["metrics"]["healthy_window"]
    for k, fault in enumerate(resolved.get("faults", [])):
        onset = fault.get("onset")
        if onset is None or (fault.get("magnitude") == 0.0 and fault.get("mode") != "stuck"):
            continue
        if start <= onset < end:
            raise ConfigError(
                f"metrics.healthy_window = [{start}, {end}] s contains the onset of faults[{k}] "
                f"({fault['type']} at {onset} s); a healthy window must end at or "
                "before the fault onsets"
            )


def load_config(path: str | Path, overrides: Mapping[str, Any] | None = None) -> dict:
    """Read, validate and resolve a TOML scenario file.

    Args:
        path: The TOML file, or the name of a shipped config.
        overrides: Dotted keys replacing values before validation, e.g.
            {"simulation.duration": 5.0}.

    A bare name (``"paper_tables"``) is a config shipped with hydftc (`hydftc.core.resources`).
    """
    path = resolve(CONFIGS, path, ConfigError)
    data = with_includes(read_toml(path, "configuration"), path)
    try:
        for dotted, value in (overrides or {}).items():  # copies: the caller's values stay
            apply_override(data, dotted, copy.deepcopy(value))
        check_depth(data, "after the overrides")
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None
    resolved = resolve_config(data, path.parent, str(path))
    check_supply(resolved["supply"], str(path))
    sim = resolved["simulation"]
    if sim["air_fraction"] > 0.0 and not sim["cavitation"]:
        raise ConfigError(f"{path}: simulation.air_fraction = {sim['air_fraction']:g} needs "
                          "simulation.cavitation = true (the air's gas law needs p > 0)")
    check_reference_against_urdf(resolved, str(path))
    check_contacts_against_urdf(resolved, str(path))
    return resolved


PUMP_KEYS = ("pump_displacement", "pump_speed", "relief_pressure", "relief_gain", "line_volume")
"""The `[supply]` keys the pump model needs (> 0)."""


def check_supply(supply: Mapping[str, Any], source: str) -> None:
    """The `[supply]` section's values fit together (the pump model only).

    Raises:
        ConfigError: One line naming the file, the key, its value and what is allowed: a
            pump key not given, or an accumulator pre-charge not below the relief pressure.
    """
    if supply["model"] != "pump":
        return
    for key in PUMP_KEYS:
        if supply[key] <= 0.0:
            raise ConfigError(f"{source}: supply.{key} = {supply[key]:g} must be > 0 with "
                              'supply.model = "pump"')
    relief = supply["relief_pressure"]
    precharge = supply["accumulator_precharge"]
    if supply["accumulator_volume"] > 0.0 and not 0.0 < precharge < relief:
        raise ConfigError(
            f"{source}: supply.accumulator_precharge = {precharge:g} Pa is outside the allowed "
            f"(0, {relief:g}) Pa: an accumulator charges only below the relief pressure "
            f"(supply.relief_pressure = {relief:g} Pa)"
        )


def read_toml(path: str | Path, what: str) -> dict:
    """Read a TOML file: UTF-8 text, valid TOML, tables nested at most `MAX_DEPTH` deep.

    Args:
        path: The file.
        what: What the file holds, for messages ("configuration", "study", ...).

    Raises:
        ConfigError: One line naming the file: unreadable, not UTF-8 (with the byte offset),
            invalid TOML or nested too deep.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise ConfigError(f"{path}: cannot read {what} ({err.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(
            f"{path}: {what} is not UTF-8 text (byte 0x{raw[err.start]:02x} at offset "
            f"{err.start}); TOML files must be UTF-8"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{path}: invalid TOML: {err}") from None
    except RecursionError:
        raise ConfigError(
            f"{path}: invalid TOML: values nested too deep for the parser; hydftc {what} files "
            f"nest at most {MAX_DEPTH} levels"
        ) from None
    check_depth(data, str(path))
    return data


def check_depth(data: Any, source: str) -> None:
    """Tables and arrays nested at most `MAX_DEPTH` levels (iterative: any depth is safe).

    Raises:
        ConfigError: Naming the first key path that is nested deeper.
    """
    stack: list[tuple[Any, str, int]] = [(data, "", 0)]
    while stack:
        node, where, depth = stack.pop()
        if depth > MAX_DEPTH:
            shown = where if len(where) <= 60 else where[:60] + "..."
            raise ConfigError(
                f"{source}: {shown} is nested {depth} levels deep; hydftc files nest at most "
                f"{MAX_DEPTH} levels"
            )
        items = node.items() if isinstance(node, dict) else (
            enumerate(node) if isinstance(node, list) else ())
        for key, child in items:
            name = f"{where}[{key}]" if isinstance(key, int) else (
                f"{where}.{key}" if where else str(key))
            stack.append((child, name, depth + 1))


def reference_check_times(config: Mapping[str, Any], reference: Reference) -> np.ndarray:
    """The controller samples at which a reference is checked (k,) [s].

    Those of the run up to the reference's `repeat_time` (one period of a sinusoid, the end of
    a polynomial), at most `REFERENCE_CHECK_POINTS` of them (evenly spaced beyond that).
    """
    sim = config["simulation"]
    step = sim["controller_period"]  # [s]
    count = max(1, round(sim["duration"] / step)) + 1
    with np.errstate(over="ignore", invalid="ignore"):  # omega = inf: one sample, q_d = NaN
        horizon = repeat_time(reference)
    if math.isfinite(horizon):
        count = min(count, math.ceil(horizon / step) + 1)
    if count <= REFERENCE_CHECK_POINTS:
        return np.arange(count) * step
    return np.linspace(0.0, (count - 1) * step, REFERENCE_CHECK_POINTS)


def check_reference_range(
    config: Mapping[str, Any],
    reference: Reference,
    joint_names: Sequence[str],
    q_min: np.ndarray,
    q_max: np.ndarray,
    robot_file: str,
) -> None:
    """The reference q_d(t) must stay within the joint limits over the whole run.

    q_d is evaluated at the controller samples of the run (`reference_check_times`: up to
    the time after which it repeats or is constant).

    Args:
        config: The resolved configuration (``[reference]``, ``[simulation]``).
        reference: The config's reference (`reference_kinds.build`).
        joint_names: Joint names in q order, (n,).
        q_min: Lower joint limits (n,) [rad] (prismatic: [m]).
        q_max: Upper joint limits (n,) [rad].
        robot_file: Name of the robot file, for the message.

    Raises:
        ConfigError: Naming the joint, the first time out of range, q_d there and the range.
    """
    t = reference_check_times(config, reference)  # (k,) [s]
    with np.errstate(over="ignore", invalid="ignore"):  # a NaN q_d is out of range below
        qd = sampled(reference, t)[0]  # (k, n)
    out = ~((qd >= q_min) & (qd <= q_max))  # (k, n), NaN included
    for i, name in enumerate(joint_names):
        if out[:, i].any():
            k = int(np.argmax(out[:, i]))
            raise ConfigError(
                f"reference of joint '{name}' leaves its range at t = {t[k]:.6g} s: q_d = "
                f"{qd[k, i]:.6g} rad, allowed [{q_min[i]:.6g}, {q_max[i]:.6g}] rad "
                f"({robot_file} <limit>); {_change_hint(config['reference'], i, len(out[0]))}"
            )


def _change_hint(section: Mapping[str, Any], i: int, n: int) -> str:
    """What to change in ``[reference]`` so that joint i of n stays in its range."""
    if section.get("kind", DEFAULT_KIND) != "sinusoid":
        return f"move the reference of joint {i} inside the joint's range"
    offset = per_joint("reference.offset", section["offset"], n)
    amplitude = per_joint("reference.amplitude", section["amplitude"], n)
    return (f"change reference.offset[{i}] = {offset[i]:g} or "
            f"reference.amplitude[{i}] = {amplitude[i]:g}")


def check_reference_against_urdf(config: Mapping[str, Any], source: str) -> None:
    """`check_reference_range` against the limits of ``robot.urdf``, when the config is loaded.

    Only urdfdom's parse is needed for the limits (milliseconds). A robot file that is not a
    regular file or does not load is left to `build_scenario`, which loads it fully and reports
    why.

    Raises:
        ConfigError: ``source: reference of joint ...`` (see `check_reference_range`).
    """
    from hydftc.model.tree import coordinates  # lazy: pinocchio only once a robot is read
    from hydftc.model.urdfdom import build_model

    urdf = Path(config["robot"]["urdf"])
    if not urdf.is_file():  # missing, a directory, a FIFO or a device: load_robot says so
        return
    try:
        joints = coordinates(build_model(urdf))  # a joint hydftc does not support: load_robot
    except HydftcError:
        return
    try:
        reference = reference_kinds.build(config["reference"], joints.names)
        check_reference_range(config, reference, joints.names, joints.lower, joints.upper,
                              urdf.name)
    except ConfigError as err:
        raise ConfigError(f"{source}: {err}") from None


def check_contacts_against_urdf(config: Mapping[str, Any], source: str) -> None:
    """Every `[[contact]]` frame is a frame of ``robot.urdf``, when the config is loaded.

    A robot file that does not load is left to `build_scenario`, as for the reference.

    Raises:
        ConfigError: ``source: contact[k].frame = ... is not a frame of the robot; frames: ...``.
    """
    if not config.get("contact"):
        return
    from hydftc.model.urdfdom import build_model  # lazy: pinocchio only once a robot is read

    urdf = Path(config["robot"]["urdf"])
    if not urdf.is_file():
        return
    try:
        model = build_model(urdf)
    except HydftcError:
        return
    check_contact_frames(config["contact"], [f.name for f in model.frames], source)


def with_includes(data: dict, path: Path) -> dict:
    """Apply the top-level ``include = ["fragment.toml", ...]`` (relative to `path`), in order.

    A fragment's values override the including file's (e.g. the ``[controller]`` thresholds
    written by ``hydftc calibrate``); fragments cannot include further files.

    Raises:
        ConfigError: If ``include`` is not a list of strings or a fragment is unreadable.
    """
    includes = data.pop("include", [])
    if not isinstance(includes, list) or not all(isinstance(i, str) for i in includes):
        raise ConfigError(f"{path}: include = {includes!r} must be a list of TOML file paths")
    for name in includes:
        fragment = path.parent / name
        try:
            tables = tomllib.loads(fragment.read_text())
        except (OSError, tomllib.TOMLDecodeError) as err:
            raise ConfigError(f"{path}: include {name!r}: cannot read {fragment} ({err})") from None
        for dotted, value in _flatten(tables):
            apply_override(data, dotted, value)
    return data


def _flatten(tables: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """{"a": {"b": 1}} -> [("a.b", 1)] (lists of tables are values)."""
    out = []
    for key, value in tables.items():
        dotted = f"{prefix}.{key}" if prefix else key
        out += _flatten(value, dotted) if isinstance(value, Mapping) else [(dotted, value)]
    return out


def split_key(dotted: str) -> list[str | int]:
    """"faults[0].final" -> ["faults", 0, "final"]: table keys (str) and list indices (int).

    Raises:
        ConfigError: If a part is empty or an index is not a non-negative integer in brackets.
    """
    parts: list[str | int] = []
    for part in dotted.split("."):
        match = _KEY_PART.fullmatch(part)
        if match is None:
            raise ConfigError(
                f"key {dotted!r}: {part!r} must be a name optionally followed by list indices, "
                "e.g. faults[0].final"
            )
        parts.append(match["name"])
        parts.extend(int(i) for i in re.findall(r"\[(\d+)\]", match["indices"]))
    return parts


def apply_override(data: dict, dotted: str, value: Any) -> None:
    """Set data[a][b][c] = value for dotted = "a.b.c", creating tables as needed.

    A part may index a list: "faults[0].final" sets data["faults"][0]["final"] and "faults[1]"
    replaces the second fault. An index equal to the list's length appends (a new table for a
    key below it); a larger index is an error.

    Raises:
        ConfigError: If the key is malformed, indexes something that is not a list, steps into
            something that is not a table or skips list entries.
    """
    parts = split_key(dotted)
    node: Any = data
    for k, part in enumerate(parts):
        last = k == len(parts) - 1
        where = _join_key(parts[: k + 1])
        if isinstance(part, int):
            if not isinstance(node, list):
                raise ConfigError(f"key {dotted!r}: {_join_key(parts[:k])} is not a list")
            if part > len(node):
                raise ConfigError(
                    f"key {dotted!r}: index {part} is out of range; "
                    f"{_join_key(parts[:k])} has {len(node)} entries"
                )
            if part == len(node):
                node.append(None if last else {})
        elif not isinstance(node, dict):
            raise ConfigError(f"key {dotted!r}: {_join_key(parts[:k])} is not a table")
        if last:
            node[part] = value
            return
        child = node[part] if isinstance(part, int) else node.get(part)
        if child is None:
            child = [] if isinstance(parts[k + 1], int) else {}
            node[part] = child
        elif not isinstance(child, dict | list):
            raise ConfigError(f"key {dotted!r}: {where} is a value, not a table or list")
        node = child


def _join_key(parts: list[str | int]) -> str:
    """["faults", 0, "final"] -> "faults[0].final"."""
    text = ""
    for part in parts:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text
