"""The kinds of ``[reference]`` section: their config schemas and how each becomes a `Reference`.

``kind`` selects the schema (``sinusoid`` when absent, today's keys):

* ``sinusoid``: offset + amplitude sin(2 pi t / period + phase) per joint;
* ``multisine``: offset per joint plus ``[[reference.terms]]``, each one sinusoid of a named
  joint (identification excitation: several per joint);
* ``waypoints``: ``[[reference.waypoints]]`` of ``time`` and ``position`` (one per joint),
  through which a quintic spline or minimum-jerk segments pass (`hydftc.scenario.trajectories`);
* ``table``: a CSV, Parquet or HDF5 file of time plus one column per joint, interpolated by the
  quintic spline (`hydftc.scenario.reference_table`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from hydftc.core.errors import ConfigError, RegistryError
from hydftc.core.registry import closest_name
from hydftc.core.schema import INF, Field, nonnegative, per_joint
from hydftc.scenario.reference import Reference, sinusoid
from hydftc.scenario.reference_table import read_table
from hydftc.scenario.trajectories import INTERPOLATIONS, interpolated

#: The kind of a ``[reference]`` without ``kind`` (today's sinusoid).
DEFAULT_KIND = "sinusoid"

_PERIOD = Field("floats", None, "s", 0.0, INF, low_open=True)


class ReferenceKind(NamedTuple):
    """One kind of reference: its schema (besides ``kind``) and its builder.

    Attributes:
        name: The ``kind`` value.
        schema: Its keys.
        build: (resolved section, joint names in q order) -> `Reference`; raises `ConfigError`
            naming the entry.
    """

    name: str
    schema: Mapping[str, Any]
    build: Callable[[Mapping[str, Any], Sequence[str]], Reference]


def _sinusoid(section: Mapping[str, Any], joints: Sequence[str]) -> Reference:
    n = len(joints)
    with np.errstate(over="ignore"):  # a tiny period: omega = inf, refused by the range check
        omega = 2.0 * np.pi / per_joint("reference.period", section["period"], n)
    return sinusoid(
        offset=per_joint("reference.offset", section["offset"], n),
        amplitude=per_joint("reference.amplitude", section["amplitude"], n),
        omega=omega,
        phase=per_joint("reference.phase", section["phase"], n),
    )


def _joint_index(where: str, name: str, joints: Sequence[str]) -> int:
    if name in joints:
        return list(joints).index(name)
    close = closest_name(name, list(joints))
    hint = f"; did you mean {close!r}?" if close else ""
    raise ConfigError(f"{where}.joint = {name!r} is not a joint of the robot; joints: "
                      f"{', '.join(joints)}{hint}")


def _multisine(section: Mapping[str, Any], joints: Sequence[str]) -> Reference:
    n = len(joints)
    terms = section["terms"]
    rows = [_joint_index(f"reference.terms[{k}]", term["joint"], joints)
            for k, term in enumerate(terms)]
    width = max([rows.count(i) for i in range(n)] + [1])
    amplitude, omega, phase = np.zeros((n, width)), np.ones((n, width)), np.zeros((n, width))
    used = [0] * n
    for row, term in zip(rows, terms, strict=True):
        j = used[row]
        amplitude[row, j] = term["amplitude"]
        omega[row, j] = 2.0 * np.pi / term["period"]
        phase[row, j] = term["phase"]
        used[row] += 1
    base = sinusoid(per_joint("reference.offset", section["offset"], n), np.zeros(n),
                    np.ones(n), np.zeros(n))
    return base._replace(amplitude=amplitude, omega=omega, phase=phase)


def _waypoints(section: Mapping[str, Any], joints: Sequence[str]) -> Reference:
    points = section["waypoints"]
    n = len(joints)
    positions = []
    for k, point in enumerate(points):
        position = np.atleast_1d(np.asarray(point["position"], dtype=float))
        if position.size != n:
            raise ConfigError(f"reference.waypoints[{k}].position has {position.size} values; "
                              f"the robot has {n} joints ({', '.join(joints)})")
        positions.append(position)
    times = np.array([point["time"] for point in points], dtype=float)
    return interpolated(times, np.reshape(positions, (len(points), n)),
                        section["interpolation"], "reference.waypoints[{k}]")


def _table(section: Mapping[str, Any], joints: Sequence[str]) -> Reference:
    times, positions = read_table(section["file"], joints, section["time_column"])
    return interpolated(times, positions, section["interpolation"],
                        f"{section['file']}: row {{k}} (after the header)")


_KIND = {"kind": Field("str", DEFAULT_KIND)}
_INTERPOLATION = Field("str", "spline", choices=INTERPOLATIONS)

KINDS: tuple[ReferenceKind, ...] = (
    ReferenceKind("sinusoid", {
        **_KIND,
        "offset": Field("floats", None, "rad"),
        "amplitude": Field("floats", None, "rad", 0.0),
        "period": _PERIOD,
        "phase": Field("floats", 0.0, "rad"),
    }, _sinusoid),
    ReferenceKind("multisine", {
        **_KIND,
        "offset": Field("floats", None, "rad"),
        "terms": [{
            "joint": Field("str"),
            "amplitude": Field("float", None, "rad", 0.0),
            "period": Field("float", None, "s", 0.0, INF, low_open=True),
            "phase": Field("float", 0.0, "rad"),
        }],
    }, _multisine),
    ReferenceKind("waypoints", {
        **_KIND,
        "interpolation": _INTERPOLATION,
        "waypoints": [{"time": nonnegative("s"), "position": Field("floats", None, "rad")}],
    }, _waypoints),
    ReferenceKind("table", {
        **_KIND,
        "file": Field("path"),
        "time_column": Field("str", "time"),
        "interpolation": _INTERPOLATION,
    }, _table),
)


class ReferenceKinds:
    """The kinds of reference by name (the config loader's ``schema(name)``)."""

    def __init__(self, kinds: Sequence[ReferenceKind]) -> None:
        self._kinds = {kind.name: kind for kind in kinds}

    def names(self) -> list[str]:
        """The kinds, in declaration order."""
        return list(self._kinds)

    def get(self, name: Any) -> ReferenceKind:
        """The kind called `name`; a miss lists the kinds."""
        if isinstance(name, str) and name in self._kinds:
            return self._kinds[name]
        close = closest_name(str(name), self.names())
        hint = f"; did you mean {close!r}?" if close else ""
        raise RegistryError(f"unknown reference kind {name!r}; known: "
                            f"{', '.join(self.names())}{hint}")

    def schema(self, name: Any) -> Mapping[str, Any]:
        """The schema of a ``[reference]`` of kind `name`."""
        return self.get(name).schema

    def build(self, section: Mapping[str, Any], joints: Sequence[str]) -> Reference:
        """The `Reference` of a resolved ``[reference]`` section, joints in q order."""
        return self.get(section.get("kind", DEFAULT_KIND)).build(section, joints)


reference_kinds = ReferenceKinds(KINDS)
