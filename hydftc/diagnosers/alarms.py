"""An alarm as compiled code writes it: one float row per sample, decoded into `Alarm`s.

A compiled diagnoser (`hydftc.compiler.diagnosers`) writes its current alarm into a row of
`ALARM_SIZE` floats, laid out as `ALARM_FIELDS`; the loop records the row every record period
(``record/alarm``). A row of NaN is "no alarm". Types, locations and modes are codes:

- fault type: the index in `FAULT_TYPES` (the catalogue's seven types, then "unknown");
- location: the index in `location_names(robot)`: the valve actuators, their chambers
  ("<actuator> cap", "<actuator> rod": a chamber and its pressure sensor share the name, the
  type tells them apart), the joints, the supplies ("supply <name>");
- mode: the index in `MODES` ("" for a plant fault).

`decode_alarms` turns recorded rows back into the `Alarm`s of `hydftc.diagnosers.base`, one
each time the verdict (type, location, mode) changes.
"""

from __future__ import annotations

import math

import numpy as np

from hydftc.diagnosers.base import UNKNOWN, Alarm
from hydftc.faults.catalogue import CHAMBERS, supplies
from hydftc.model.robot import Robot

#: The columns of an alarm row, in order.
ALARM_FIELDS = ("time", "fault_type", "location", "mode", "magnitude", "explained",
                "runner_up_type", "runner_up_location", "runner_up_explained")
ALARM_SIZE = len(ALARM_FIELDS)
TIME, TYPE, LOCATION, MODE, MAGNITUDE, EXPLAINED, RUNNER_TYPE, RUNNER_LOCATION, \
    RUNNER_EXPLAINED = range(ALARM_SIZE)
#: Fault-type codes: the catalogue's types (`hydftc.faults.catalogue.BUILTIN_TYPES`), "unknown".
FAULT_TYPES = ("internal_leakage", "external_leakage", "supply_pressure_drop",
               "valve_gain_loss", "valve_bias", "position_sensor", "pressure_sensor", UNKNOWN)
#: Mode codes of sensor faults ("" for a plant fault).
MODES = ("", "bias", "gain", "stuck", "noise", "drift")


def type_code(name: str) -> int:
    """The code of fault type `name` (ValueError if it has none)."""
    return FAULT_TYPES.index(name)


def location_names(robot: Robot) -> tuple[str, ...]:
    """Every location an alarm may name, in code order (module docstring)."""
    valves = [spec.name for spec in robot.valve_actuators]
    chambers = [f"{name} {chamber}" for name in valves for chamber in CHAMBERS]
    return (*valves, *chambers, *robot.joint_names,
            *(f"supply {name}" for name in supplies(robot)))


def location_code(robot: Robot, name: str) -> int:
    """The code of location `name` (ValueError if the robot has no such location)."""
    return location_names(robot).index(name)


def empty_alarm() -> np.ndarray:
    """A row meaning "no alarm" (ALARM_SIZE,)."""
    return np.full(ALARM_SIZE, np.nan)


def _name(names: tuple[str, ...], code: float) -> str:
    return names[int(code)] if math.isfinite(code) and 0 <= code < len(names) else ""


def decode_alarm(robot: Robot, row: np.ndarray, names: tuple[str, ...] | None = None) \
        -> Alarm | None:
    """The `Alarm` of one row (None for a row of no alarm)."""
    if not math.isfinite(row[TYPE]):
        return None
    names = location_names(robot) if names is None else names
    runner = " ".join(part for part in (_name(FAULT_TYPES, row[RUNNER_TYPE]),
                                        _name(names, row[RUNNER_LOCATION])) if part)
    return Alarm(float(row[TIME]), _name(FAULT_TYPES, row[TYPE]), _name(names, row[LOCATION]),
                 float(row[MAGNITUDE]), float(row[EXPLAINED]), runner,
                 float(row[RUNNER_EXPLAINED]), _name(MODES, row[MODE]))


def decode_alarms(robot: Robot, rows: np.ndarray) -> tuple[Alarm, ...]:
    """The alarms of recorded rows (R, ALARM_SIZE): one each time the verdict changes."""
    names = location_names(robot)
    alarms: list[Alarm] = []
    last: tuple[float, ...] | None = None
    for row in np.asarray(rows, dtype=float):
        key = tuple(np.nan_to_num(row[[TYPE, LOCATION, MODE]], nan=-1.0))
        if not math.isfinite(row[TYPE]):
            last = None  # cleared: the same verdict again is a new alarm
            continue
        if key == last:
            continue
        last = key
        found = decode_alarm(robot, row, names)
        if found is not None:
            alarms.append(found)
    return tuple(alarms)
