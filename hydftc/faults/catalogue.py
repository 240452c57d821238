"""The built-in fault types: what hydraulic engineers see on real machines.

Each declaration gives the type's own fields and the few lines saying where it acts
(`hydftc.faults.base.FaultType`). Magnitudes, units and sources: docs/assumptions.md (F1-F10).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hydftc.core.schema import INF, Field, nonnegative
from hydftc.faults.base import Effect, Fault, FaultType
from hydftc.model.annotations import DEFAULT_SUPPLY
from hydftc.model.robot import Robot

CHAMBERS = ("cap", "rod")


def actuator_index(fault: Fault, robot: Robot, key: str = "actuator") -> int:
    """Index of the actuator (valve) named by the entry's field `key`."""
    names = [spec.name for spec in robot.valve_actuators]  # one per valve
    name = fault.parameters.get(key)
    if name not in names:
        grouped = [names[robot.valve_groups.valve_of[k]]
                   for k, spec in enumerate(robot.all_actuators) if spec.name == name]
        group = (f" ('{name}' is a cylinder of valve group '{grouped[0]}', whose one pressure "
                 "pair makes its faults the group's, docs/assumptions.md A104)" if grouped else "")
        raise fault.fail(key, f"actuators of {robot.name}: {', '.join(names)}{group}")
    return names.index(name)


def supplies(robot: Robot) -> dict[str, list[int]]:
    """Supply name -> indices of the actuators it feeds (`supply` of the annotation)."""
    groups: dict[str, list[int]] = {}
    for i in range(len(robot.valve_actuators)):
        groups.setdefault(robot.valve_supply(i), []).append(i)
    return groups


def _actuator_target(entry: Mapping[str, Any]) -> str:
    return str(entry["actuator"])


def _on_actuator(channel: str, leakage: bool = False):
    """Effects of a fault acting on one channel of its actuator with its own magnitude."""

    def effects(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
        return (Effect(channel, actuator_index(fault, robot), fault.magnitude),)

    return effects


def _external_leakage(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    i = actuator_index(fault, robot)
    chamber = fault.parameters["chamber"]
    chambers = CHAMBERS if chamber == "both" else (chamber,)
    return tuple(Effect(f"external_leakage_{c}", i, fault.magnitude) for c in chambers)


def _supply_drop(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    supply, actuator = fault.parameters["supply"], fault.parameters["actuator"]
    if bool(supply) == bool(actuator):
        raise fault.fail("supply", "give exactly one of supply (a supply name) and actuator")
    groups = supplies(robot)
    if actuator:
        rows = [actuator_index(fault, robot)]
    elif supply in groups:
        rows = groups[supply]
    else:
        raise fault.fail("supply", f"supplies of {robot.name}: {', '.join(groups)}")
    for i in rows:
        spec = robot.valve_actuators[i]
        margin = spec.supply_pressure - spec.return_pressure
        if fault.magnitude >= margin:
            raise fault.fail(
                "magnitude", f"a drop below Ps - Pr = {margin:g} Pa of actuator {spec.name!r}"
            )
    return tuple(Effect("supply_drop", i, fault.magnitude) for i in rows)


def _supply_rows(fault: Fault, robot: Robot) -> list[int]:
    """The valves of the entry's supply (the supply model reads its first valve's row)."""
    groups = supplies(robot)
    if fault.parameters["supply"] not in groups:
        raise fault.fail("supply", f"supplies of {robot.name}: {', '.join(groups)}")
    return groups[fault.parameters["supply"]]


def _pump_wear(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    # magnitude is the delivered fraction of the pump's flow; the channel holds the loss
    return tuple(Effect("pump_wear", i, 1.0 - fault.magnitude) for i in _supply_rows(fault, robot))


def _relief_stuck_open(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    return tuple(Effect("relief_stuck_open", i, fault.magnitude)
                 for i in _supply_rows(fault, robot))


def _valve_gain_loss(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    # magnitude is the remaining factor on k_q; the channel holds the loss 1 - factor
    return (Effect("valve_gain_loss", actuator_index(fault, robot), 1.0 - fault.magnitude),)


def _valve_bias(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    i = actuator_index(fault, robot)
    spec = robot.valve_actuators[i]
    span = spec.u_max - spec.u_min
    if abs(fault.magnitude) > span:
        raise fault.fail("magnitude", f"|bias| <= the valve's range u_max - u_min = {span:g} V")
    return (Effect("valve_bias", i, fault.magnitude),)


def _sensor_effect(fault: Fault, row: int) -> tuple[Effect, ...]:
    """The effect of a sensor fault of the entry's mode on measurement row `row`."""
    mode, magnitude = fault.parameters["mode"], fault.magnitude
    if mode == "stuck":
        return (Effect("sensor_stuck", row, 1.0),)
    if mode == "noise" and magnitude < 0.0:
        raise fault.fail("magnitude", "a noise standard deviation >= 0")
    if mode == "gain" and magnitude <= -1.0:
        raise fault.fail("magnitude", "a gain error > -1 (the sensor's gain 1 + error > 0)")
    channel = {"bias": "sensor_offset", "drift": "sensor_offset", "noise": "sensor_noise",
               "gain": "sensor_gain_error"}[mode]
    return (Effect(channel, row, magnitude, drift=mode == "drift"),)


def _position_sensor(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    joint = fault.parameters["joint"]
    if joint not in robot.joint_names:
        raise fault.fail("joint", f"joints of {robot.name}: {', '.join(robot.joint_names)}")
    return _sensor_effect(fault, robot.joint_names.index(joint))


def _pressure_sensor(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    i = actuator_index(fault, robot)
    offset = robot.n + CHAMBERS.index(fault.parameters["chamber"]) * len(robot.valve_actuators)
    return _sensor_effect(fault, offset + i)


def _supply_sensor(fault: Fault, robot: Robot) -> tuple[Effect, ...]:
    i = actuator_index(fault, robot)
    if not robot.supply_sensed[i]:
        sensed = [spec.name for spec, s in zip(robot.valve_actuators, robot.supply_sensed,
                                               strict=True) if s]
        raise fault.fail("actuator", f"{robot.path.name} declares a supply-pressure sensor "
                         f"(<hydftc:supply_sensor supply=...>) on "
                         f"{', '.join(robot.supply_sensors) or 'no supply'}; actuators with "
                         f"one: {', '.join(sensed) or 'none'}")
    return _sensor_effect(fault, robot.n + 2 * len(robot.valve_actuators) + i)


def _sensor_unit(measured: str):
    """The unit of a sensor fault's recorded value by its mode.

    An offset (a drift's grown offset included) and a noise std are in the measured quantity's
    `measured` unit; a gain error and the stuck-at flag (1 while stuck) are pure numbers.
    """

    def unit(entry: Mapping[str, Any]) -> str:
        return measured if entry["mode"] in ("bias", "drift", "noise") else "-"

    return unit


_ACTUATOR = {"actuator": Field("str")}
LEAKAGE_UNIT = "m^3/(s sqrt(Pa))"  # a leakage coefficient: flow per square root of pressure
# The position sensor's unit is q's in the record: rad (a prismatic joint's m under that label).
POSITION_UNIT = "rad"

BUILTIN_TYPES = (
    FaultType(
        "internal_leakage", "cross-piston leakage C_t sqrt(P1 - P2), eq. (7) of the paper",
        nonnegative(LEAKAGE_UNIT, high=1e-6), _ACTUATOR,
        _on_actuator("internal_leakage"), _actuator_target, leakage=True, unit=LEAKAGE_UNIT,
    ),
    FaultType(
        "external_leakage", "leakage of a chamber to tank, C_e sqrt(P_i - P_r)",
        nonnegative(LEAKAGE_UNIT, high=1e-6),
        {**_ACTUATOR, "chamber": Field("str", "cap", choices=(*CHAMBERS, "both"))},
        _external_leakage, lambda e: f"{e['actuator']} {e['chamber']}", unit=LEAKAGE_UNIT,
    ),
    FaultType(
        "supply_pressure_drop", "supply pressure P_s falls (pump wear, relief valve fault)",
        nonnegative("Pa"),
        {"supply": Field("str", ""), "actuator": Field("str", "")},
        _supply_drop, lambda e: f"supply {e['supply']}" if e["supply"] else e["actuator"],
        unit="Pa",
    ),
    FaultType(
        "valve_gain_loss", "valve flow gain k_q scaled by a factor (spool wear, contamination)",
        Field("float", None, "- (remaining factor on k_q)", 0.0, 1.0, low_open=True),
        _ACTUATOR, _valve_gain_loss, _actuator_target,
        unit="-",  # the recorded value is the loss 1 - factor, a pure number as the factor
    ),
    FaultType(
        "valve_bias", "spool null shift: an offset voltage on the command",
        Field("float", None, "V", -INF, INF), _ACTUATOR, _valve_bias, _actuator_target,
        unit="V",
    ),
    FaultType(
        "pump_wear", "worn pump: it delivers a fraction of its flow D omega (supply model only)",
        Field("float", None, "- (delivered fraction of the pump's flow)", 0.0, 1.0,
              low_open=True),
        {"supply": Field("str", DEFAULT_SUPPLY)}, _pump_wear,
        lambda e: f"supply {e['supply']}", unit="-",  # recorded: the lost fraction
    ),
    FaultType(
        "relief_stuck_open", "relief valve stuck open: it passes f k_r (Ps - Pr) at any Ps "
        "(supply model only)",
        Field("float", None, "- (opening f of the relief valve)", 0.0, 1.0, low_open=True),
        {"supply": Field("str", DEFAULT_SUPPLY)}, _relief_stuck_open,
        lambda e: f"supply {e['supply']}", unit="-",
    ),
    FaultType(
        "position_sensor", "joint position sensor: bias, drift, stuck-at or noise burst",
        Field("float", 0.0, "rad or m (bias, noise std), rad/s or m/s (drift)", -INF, INF),
        {"joint": Field("str"),
         "mode": Field("str", "bias", choices=("bias", "drift", "stuck", "noise"))},
        _position_sensor, lambda e: f"{e['joint']} position sensor",
        unit=_sensor_unit(POSITION_UNIT),
    ),
    FaultType(
        "pressure_sensor", "chamber pressure sensor: bias, stuck-at or gain error",
        Field("float", 0.0, "Pa (bias), - (gain error)", -INF, INF),
        {**_ACTUATOR, "chamber": Field("str", "cap", choices=CHAMBERS),
         "mode": Field("str", "bias", choices=("bias", "stuck", "gain"))},
        _pressure_sensor, lambda e: f"{e['actuator']} {e['chamber']} pressure sensor",
        unit=_sensor_unit("Pa"),
    ),
    FaultType(
        "supply_sensor", "supply-pressure sensor at a valve's supply port: bias, stuck-at or "
        "gain error (only where the robot declares <hydftc:supply_sensor>)",
        Field("float", 0.0, "Pa (bias), - (gain error)", -INF, INF),
        {**_ACTUATOR, "mode": Field("str", "bias", choices=("bias", "stuck", "gain"))},
        _supply_sensor, lambda e: f"{e['actuator']} supply pressure sensor",
        unit=_sensor_unit("Pa"),
    ),
)
