"""Studies: a base scenario, overrides and axes to vary, expanded into validated runs.

A study is a TOML file (``configs/sweep_*.toml``)::

    [study]
    name = "leakage"                 # optional (default: the file's stem)
    description = "..."              # optional, shown in the report
    base = "paper_tables.toml"       # scenario file, relative to this file (required)
    seed = 7                         # seed of the random axes (default 0)
    controller = "proposed"          # controller when no axis is named "controller"

    [overrides]                      # applied to every run, before the axes
    "simulation.duration" = 14.0     # dotted keys as in ``--set``; a nested table is read
    faults = [{actuator = "hip_cylinder", onset = 6.0, final = 1e-9}]  # as dotted keys too

    [[axis]]
    key = "faults[0].final"          # any dotted config key (list indices allowed) or
    values = [0.0, 0.7e-9, 1.5e-9]   # "controller" (the controller name)

    [[axis]]
    key = "noise.position_std"
    range = {start = 0.0, stop = 2e-4, num = 3}          # numpy.linspace, stop included

    [[axis]]
    key = "controller.detection_threshold"
    random = {distribution = "loguniform", low = 1e4, high = 1e5, count = 4}
    group = "g"                      # optional: axes of one group are zipped

Each axis gives one list of values: ``values`` as written, ``range`` evenly spaced, or
``random`` drawn (``uniform`` or ``loguniform`` in [low, high]) from a generator seeded by the
study's seed and the axis key, so the same file always gives the same draws. An integer config
field (e.g. ``noise.seed``) gets integers. Axes without a ``group`` and whole groups combine as a
Cartesian product, in file order (the last axis varies fastest); the axes of one group are
zipped: they must have the same number of values and vary together.

Every key is checked against the scenario schema and every table of the study file against its
allowed keys, with the nearest valid name suggested. The base scenario with the overrides must be
valid; each run's configuration is then validated with `resolve_config` at expansion. A run
whose combination is invalid keeps its ConfigError message (`Run.error`) and is recorded as
failed without being simulated; it does not stop the study.

A run's id is a hash of its controller and its fully resolved configuration (the robot file as
a path relative to the study file), so the same study file maps to the same ids on any machine,
and a change to the base file, an override or a default changes them.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hydftc.controllers.names import PROPOSED
from hydftc.controllers.registry import registry
from hydftc.core.errors import ConfigError, HydftcError
from hydftc.simulation.config import (
    SCHEMA,
    Field,
    Tagged,
    _suggest,
    apply_override,
    read_toml,
    resolve_config,
    split_key,
)
from hydftc.studies.sweep.diagnosis import check_diagnosers

#: The axis key that varies the controller name instead of a config value.
CONTROLLER_KEY = "controller"
#: Controller of a study that neither names one nor sweeps them.
DEFAULT_CONTROLLER = PROPOSED
#: Characters of the hexadecimal sha256 digest kept as the run id (48 bits).
ID_LENGTH = 12
#: Random distributions of a ``random`` axis.
DISTRIBUTIONS = ("uniform", "loguniform")

_STUDY_KEYS = ("name", "description", "base", "seed", "controller", "diagnosers")
_TOP_KEYS = ("study", "overrides", "axis")
_AXIS_KEYS = ("key", "values", "range", "random", "group")
_RANGE_KEYS = ("start", "stop", "num")
_RANDOM_KEYS = ("distribution", "low", "high", "count")


@dataclass(frozen=True)
class Axis:
    """One swept key and its values.

    Attributes:
        key: Dotted config key, or "controller".
        values: The values, in order (plain Python values).
        group: Axes sharing a group vary together (zipped); None: an axis of its own.
    """

    key: str
    values: tuple[Any, ...]
    group: str | None = None


@dataclass(frozen=True)
class Run:
    """One expanded run of a study.

    Attributes:
        id: Stable hash of the controller and the resolved configuration.
        index: Position in the expansion (0-based).
        controller: Registered controller name.
        values: Swept key -> value of this run, in axis order.
        config: Resolved configuration (None when the combination is invalid).
        error: Why the combination is invalid (None when valid).
        diagnosers: The study's diagnosers (name -> parameters), run offline on the run's
            recorded measurements (`hydftc.studies.sweep.diagnosis`); not part of the id.
    """

    id: str
    index: int
    controller: str
    values: Mapping[str, Any]
    config: dict | None
    error: str | None = None
    diagnosers: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def label(self) -> str:
        """``key=value`` pairs of the swept values, for listings."""
        return " ".join(f"{k}={_short(v)}" for k, v in self.values.items())


@dataclass(frozen=True)
class Study:
    """A validated study file.

    Attributes:
        name: Study name.
        path: The study file.
        base: The base scenario file.
        seed: Seed of the random axes.
        controller: Controller when no axis sweeps "controller".
        overrides: Dotted key -> value applied to every run.
        axes: The axes, in file order.
        description: Free text shown in the report.
        diagnosers: ``[study.diagnosers]``: registered diagnoser name -> its parameters.
    """

    name: str
    path: Path
    base: Path
    seed: int
    controller: str
    overrides: Mapping[str, Any]
    axes: tuple[Axis, ...]
    description: str = ""
    diagnosers: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    _base_data: dict = field(default_factory=dict, repr=False, compare=False)

    def expand(self) -> tuple[Run, ...]:
        """All runs of the study (see `expand_study`)."""
        return expand_study(self)


# --------------------------------------------------------------------------- loading
def load_study(path: str | Path) -> Study:
    """Read and validate a study file.

    Raises:
        ConfigError: On an unreadable file, invalid TOML, an unknown key (with the nearest
            valid one), a malformed axis, an unknown controller, or a base scenario that is
            invalid with the overrides; the message starts with the file name.
    """
    path = Path(path)
    data = read_toml(path, "study")
    try:
        return _parse_study(path, data)
    except (ConfigError, HydftcError) as err:
        raise ConfigError(f"{path}: {err}") from None


def _parse_study(path: Path, data: dict) -> Study:
    _check_keys("", data, _TOP_KEYS)
    head = data.get("study")
    if not isinstance(head, dict):
        raise ConfigError("missing table [study] (with at least base = \"<scenario>.toml\")")
    _check_keys("study", head, _STUDY_KEYS)
    if not isinstance(head.get("base"), str):
        raise ConfigError("study.base must be the path of the base scenario file (a string)")
    seed = head.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"study.seed = {seed!r} must be a non-negative integer")
    controller = head.get("controller", DEFAULT_CONTROLLER)
    _check_controller("study.controller", controller)
    diagnosers = check_diagnosers("study.diagnosers", head.get("diagnosers", {}))

    overrides = data.get("overrides", {})
    if not isinstance(overrides, dict):
        raise ConfigError("overrides must be a table of dotted keys, e.g. "
                          "\"simulation.duration\" = 14.0")
    overrides = _flatten(overrides)
    for key in overrides:
        if key == CONTROLLER_KEY:
            raise ConfigError("overrides.controller: set the controller with study.controller "
                              "or sweep it with an axis key = \"controller\"")
        check_key(key, f"overrides.{key!r}")

    raw_axes = data.get("axis", [])
    if not isinstance(raw_axes, list) or not all(isinstance(a, dict) for a in raw_axes):
        raise ConfigError("axis must be an array of tables ([[axis]])")
    axes = tuple(_parse_axis(k, a, seed) for k, a in enumerate(raw_axes))
    keys = [a.key for a in axes]
    for key in keys:
        if keys.count(key) > 1:
            raise ConfigError(f"axis key {key!r} appears {keys.count(key)} times; "
                              "give it one axis with all its values")
    _group_sizes(axes)

    base = (path.parent / head["base"]).resolve()
    try:
        base_data = read_toml(base, "configuration")
    except ConfigError as err:
        raise ConfigError(f"study.base = {head['base']!r}: {err}") from None
    merged = copy.deepcopy(base_data)
    for key, value in overrides.items():
        apply_override(merged, key, value)
    resolve_config(merged, base.parent, f"{base} with the study's overrides")
    return Study(
        name=str(head.get("name", path.stem)), path=path.resolve(), base=base, seed=seed,
        controller=controller, overrides=overrides, axes=axes,
        description=str(head.get("description", "")), diagnosers=diagnosers,
        _base_data=base_data,
    )


def _check_keys(where: str, table: Mapping[str, Any], valid: Sequence[str]) -> None:
    for key in table:
        if key not in valid:
            name = f"{where}.{key}" if where else key
            raise ConfigError(f"unknown key {name}; " + _suggest(key, list(valid)))


def _check_controller(where: str, name: Any) -> None:
    if not isinstance(name, str):
        raise ConfigError(f"{where} = {name!r} must be a controller name (a string)")
    registry.factory(name)  # RegistryError lists the registered names and the nearest one


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """{"a": {"b": 1}, "c.d": 2} -> {"a.b": 1, "c.d": 2} (lists and values are leaves)."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        dotted = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            flat.update(_flatten(value, dotted))
        else:
            flat[dotted] = value
    return flat


def check_key(dotted: str, where: str | None = None) -> Field | None:
    """Check a dotted key (list indices allowed) against the scenario schema.

    Args:
        dotted: E.g. "faults[0].final" or "controller.rate_differentiator.lipschitz".
        where: Name used in messages (default: the key).

    Returns:
        The Field at the key, or None if the key names a table or a list entry.

    Raises:
        ConfigError: On an unknown name (with the nearest valid one), an index into something
            that is not a list, or a key below a value.
    """
    where = where or repr(dotted)
    node: Any = SCHEMA
    for part in split_key(dotted):
        if isinstance(node, Tagged):  # a fault entry: any field of any registered type
            node = node.all_fields()
        if isinstance(part, int):
            if not isinstance(node, list):
                raise ConfigError(f"{where}: [{part}] indexes something that is not a list")
            node = node[0]
        elif isinstance(node, Field):
            raise ConfigError(f"{where}: {part!r} is below a value")
        elif isinstance(node, list):
            raise ConfigError(f"{where}: {part!r} needs a list index first, e.g. faults[0]")
        elif part not in node:
            raise ConfigError(f"{where}: unknown key {part!r}; " + _suggest(part, list(node)))
        else:
            node = node[part]
    return node if isinstance(node, Field) else None


# --------------------------------------------------------------------------- axes
def _parse_axis(k: int, table: dict, seed: int) -> Axis:
    where = f"axis[{k}]"
    _check_keys(where, table, _AXIS_KEYS)
    key = table.get("key")
    if not isinstance(key, str):
        raise ConfigError(f"{where}.key must be a dotted config key or \"controller\"")
    where = f"{where} (key {key!r})"
    field_ = None if key == CONTROLLER_KEY else check_key(key, where)
    kinds = [name for name in ("values", "range", "random") if name in table]
    if len(kinds) != 1:
        raise ConfigError(f"{where} must have exactly one of values, range, random; "
                          f"got {', '.join(kinds) or 'none'}")
    group = table.get("group")
    if group is not None and not isinstance(group, str):
        raise ConfigError(f"{where}.group = {group!r} must be a string")
    kind = kinds[0]
    if kind == "values":
        values = table["values"]
        if not isinstance(values, list) or not values:
            raise ConfigError(f"{where}.values must be a non-empty list")
    elif kind == "range":
        values = _range_values(where, table["range"])
    else:
        values = _random_values(where, table["random"], seed, key)
    if field_ is not None and field_.kind == "int":
        values = [_as_int(where, v) for v in values]
    if key == CONTROLLER_KEY:
        for v in values:
            _check_controller(f"{where}.values", v)
    canon = [_canonical(v) for v in values]
    for i, c in enumerate(canon):
        if group is None and c in canon[:i]:  # in a group, only whole combinations count
            raise ConfigError(f"{where}: value {values[i]!r} appears twice")
    return Axis(key, tuple(values), group)


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(f"{where} = {value!r} must be a finite number")
    return float(value)


def _count(where: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(f"{where} = {value!r} must be a positive integer")
    return value


def _complete_table(where: str, table: Any, keys: Sequence[str]) -> None:
    """Require `table` to be a table with exactly `keys` (unknown ones get "did you mean")."""
    if not isinstance(table, dict):
        raise ConfigError(f"{where} must be a table {{{', '.join(keys)}}}")
    _check_keys(where, table, keys)
    missing = [k for k in keys if k not in table]
    if missing:
        raise ConfigError(f"{where} is missing {', '.join(missing)}")


def _range_values(where: str, table: Any) -> list[float]:
    _complete_table(f"{where}.range", table, _RANGE_KEYS)
    start = _number(f"{where}.range.start", table["start"])
    stop = _number(f"{where}.range.stop", table["stop"])
    num = _count(f"{where}.range.num", table["num"])
    return [float(v) for v in np.linspace(start, stop, num)]


def _random_values(where: str, table: Any, seed: int, key: str) -> list[float]:
    _complete_table(f"{where}.random", table, _RANDOM_KEYS)
    dist = table["distribution"]
    if dist not in DISTRIBUTIONS:
        raise ConfigError(f"{where}.random.distribution = {dist!r}; allowed: "
                          f"{', '.join(DISTRIBUTIONS)}")
    low = _number(f"{where}.random.low", table["low"])
    high = _number(f"{where}.random.high", table["high"])
    count = _count(f"{where}.random.count", table["count"])
    if not low <= high or (dist == "loguniform" and low <= 0.0):
        bound = "0 < low <= high" if dist == "loguniform" else "low <= high"
        raise ConfigError(f"{where}.random: low = {low:g}, high = {high:g} must satisfy {bound}")
    # One generator per axis, seeded by the study's seed and the key (not the axis position).
    rng = np.random.default_rng([seed, zlib.crc32(key.encode())])
    if dist == "uniform":
        draws = rng.uniform(low, high, count)
    else:
        draws = np.exp(rng.uniform(math.log(low), math.log(high), count))
    return [float(v) for v in draws]


def _as_int(where: str, value: Any) -> Any:
    if isinstance(value, float) and math.isfinite(value):
        return round(value)
    return value  # anything else is left to resolve_config to reject


def _group_sizes(axes: tuple[Axis, ...]) -> dict[str, int]:
    sizes: dict[str, int] = {}
    for axis in axes:
        if axis.group is None:
            continue
        size = sizes.setdefault(axis.group, len(axis.values))
        if size != len(axis.values):
            raise ConfigError(
                f"axes of group {axis.group!r} are zipped and need the same number of values; "
                f"{axis.key!r} has {len(axis.values)}, the group's first axis {size}"
            )
    return sizes


def _combinations(axes: tuple[Axis, ...]) -> list[dict[str, Any]]:
    """Cartesian product of the groups (an ungrouped axis is a group of one), zipped within."""
    blocks: list[list[Axis]] = []
    seen: dict[str, list[Axis]] = {}
    for axis in axes:
        if axis.group is None:
            blocks.append([axis])
        elif axis.group in seen:
            seen[axis.group].append(axis)
        else:
            seen[axis.group] = [axis]
            blocks.append(seen[axis.group])
    factors = [
        [{a.key: a.values[i] for a in block} for i in range(len(block[0].values))]
        for block in blocks
    ]
    combos = []
    for parts in itertools.product(*factors):
        values: dict[str, Any] = {}
        for part in parts:
            values.update(part)
        combos.append({a.key: values[a.key] for a in axes})  # axis order
    return combos


# --------------------------------------------------------------------------- expansion
def expand_study(study: Study) -> tuple[Run, ...]:
    """All runs of `study`, each validated, with stable ids; identical runs appear once.

    Returns:
        The runs in expansion order (`Run.index` 0, 1, ...).
    """
    runs: list[Run] = []
    ids: set[str] = set()
    for values in _combinations(study.axes):
        controller = values.get(CONTROLLER_KEY, study.controller)
        data = copy.deepcopy(study._base_data)
        config, error = None, None
        try:
            for key, value in {**study.overrides, **values}.items():
                if key != CONTROLLER_KEY:
                    apply_override(data, key, copy.deepcopy(value))
            config = resolve_config(data, study.base.parent,
                                    f"{study.path.name}: run {len(runs)} ({study.base.name} "
                                    "with the overrides and this run's values)")
        except ConfigError as err:
            error = str(err)
        run_id = run_hash(controller, config if config is not None else data, study.path.parent)
        if run_id in ids:
            continue
        ids.add(run_id)
        runs.append(Run(run_id, len(runs), controller, values, config, error,
                        study.diagnosers))
    return tuple(runs)


def run_hash(controller: str, config: Mapping[str, Any], root: Path) -> str:
    """Stable id of a run: sha256 of the controller and the canonical JSON of its config.

    The robot file is hashed as a path relative to `root` (the study file's directory), so ids
    do not depend on where the repository is checked out.
    """
    config = copy.deepcopy(dict(config))
    urdf = config.get("robot", {}).get("urdf") if isinstance(config.get("robot"), dict) else None
    if isinstance(urdf, str) and os.path.isabs(urdf):
        config["robot"]["urdf"] = Path(os.path.relpath(urdf, root)).as_posix()
    text = _canonical({"controller": controller, "config": config})
    return hashlib.sha256(text.encode()).hexdigest()[:ID_LENGTH]


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


def _short(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, dict | list):
        return _canonical(value)
    return str(value)
