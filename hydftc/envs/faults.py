"""Faults of an episode, drawn from the catalogue with a seeded generator.

`FaultDraw` says which fault types an episode may hold, how many, when they start and how
large they are; `draw_faults` turns it and a `numpy.random.Generator` into ``[[faults]]``
entries for the episode's config, validated there as any config's faults are. The target of
each fault (actuator, chamber, joint, sensor mode) is drawn uniformly among the robot's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hydftc.core.errors import ConfigError, RegistryError
from hydftc.faults import fault_types
from hydftc.faults.catalogue import CHAMBERS, supplies
from hydftc.model.robot import Robot

#: Default size range (low, high) per fault type and mode [the magnitude's unit]: from zero to
#: the larger of the two sizes of configs/fault_catalogue.toml (docs/assumptions.md F1-F9);
#: signed where the fault has a sign (bias, gain error). docs/assumptions.md A192.
DEFAULT_SIZES: Mapping[str, tuple[float, float]] = {
    "internal_leakage": (0.0, 1.5e-9),
    "external_leakage": (0.0, 1.5e-9),
    "supply_pressure_drop": (0.0, 3.68e6),
    "valve_gain_loss": (0.73, 1.0),  # the remaining factor on k_q
    "valve_bias": (-0.66, 0.66),
    "position_sensor.bias": (-0.02, 0.02),
    "position_sensor.drift": (-5e-3, 5e-3),
    "position_sensor.noise": (0.0, 5e-3),
    "pressure_sensor.bias": (-1.6e6, 1.6e6),
    "pressure_sensor.gain": (-0.2, 0.0),
}
#: The types drawn by default: the seven of the catalogue study (configs/fault_catalogue.toml),
#: which act on every robot; the supply model's (pump_wear, relief_stuck_open) and the supply
#: sensor's need a robot and config that have them, and are drawn only when named, with sizes.
DEFAULT_TYPES = ("internal_leakage", "external_leakage", "supply_pressure_drop",
                 "valve_gain_loss", "valve_bias", "position_sensor", "pressure_sensor")
#: Sensor modes drawn per sensor type; "stuck" has no size.
SENSOR_MODES = {"position_sensor": ("bias", "drift", "stuck", "noise"),
                "pressure_sensor": ("bias", "stuck", "gain")}


@dataclass(frozen=True)
class FaultDraw:
    """How an episode's faults are drawn.

    Attributes:
        types: Fault types an episode may hold (names of `hydftc.faults.fault_types`; default
            `DEFAULT_TYPES`).
        count: Faults per episode [-] (0: healthy episodes).
        onset: (earliest, latest) onset, uniform [s].
        profile: Time profile of every drawn fault (`hydftc.faults.registry.PROFILES`).
        sizes: Size range per type, or per "type.mode" for the sensors [the magnitude's unit];
            entries replace those of `DEFAULT_SIZES`.
    """

    types: tuple[str, ...] = DEFAULT_TYPES
    count: int = 1
    onset: tuple[float, float] = (0.0, 0.0)
    profile: str = "step"
    sizes: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in self.types:
            try:
                fault_types.get(name)
            except RegistryError as err:
                raise ConfigError(f"FaultDraw.types: {err}") from None
            if name not in DEFAULT_TYPES:
                raise ConfigError(f"FaultDraw.types: {name!r} is not drawn in episodes (it needs "
                                  "a supply model or a sensor the draw does not set up); "
                                  f"allowed: {', '.join(DEFAULT_TYPES)}")
        if self.count < 0:
            raise ConfigError(f"FaultDraw.count = {self.count}: a number of faults >= 0")
        low, high = self.onset
        if not 0.0 <= low <= high:
            raise ConfigError(f"FaultDraw.onset = {self.onset}: (earliest, latest) with "
                              "0 <= earliest <= latest [s]")
        for key, (low, high) in self.sizes.items():
            if key not in DEFAULT_SIZES or not low <= high:
                raise ConfigError(f"FaultDraw.sizes[{key!r}] = {(low, high)}: keys "
                                  f"{', '.join(DEFAULT_SIZES)}, with low <= high")

    def size_range(self, key: str) -> tuple[float, float]:
        """(low, high) of the fault type or "type.mode" `key`."""
        return self.sizes.get(key, DEFAULT_SIZES[key])


def _target(name: str, robot: Robot, rng: np.random.Generator) -> dict[str, Any]:
    """The target fields of a fault of type `name`, drawn among the robot's."""
    actuators = [spec.name for spec in robot.valve_actuators]

    def pick(options):
        return options[int(rng.integers(len(options)))]

    if name == "supply_pressure_drop":
        return {"supply": pick(list(supplies(robot)))}
    if name == "position_sensor":
        return {"joint": pick(list(robot.joint_names)), "mode": pick(SENSOR_MODES[name])}
    target = {"actuator": pick(actuators)}
    if name in ("external_leakage", "pressure_sensor"):
        target["chamber"] = pick(CHAMBERS)
    if name == "pressure_sensor":
        target["mode"] = pick(SENSOR_MODES[name])
    return target


def draw_faults(draw: FaultDraw, robot: Robot, rng: np.random.Generator) -> list[dict]:
    """`draw.count` ``[[faults]]`` entries for one episode on `robot` (see `FaultDraw`)."""
    entries = []
    for _ in range(draw.count if draw.types else 0):
        name = draw.types[int(rng.integers(len(draw.types)))]
        entry = {"type": name, **_target(name, robot, rng), "profile": draw.profile,
                 "onset": float(rng.uniform(*draw.onset))}
        if entry.get("mode") != "stuck":
            key = f"{name}.{entry['mode']}" if "mode" in entry else name
            entry["magnitude"] = float(rng.uniform(*draw.size_range(key)))
        entries.append(entry)
    return entries


def inert_faults(robot: Robot) -> list[dict]:
    """Faults of size zero on every plant channel (on the first valve): no effect on the plant.

    Appended to every drawn episode, they keep each plant fault channel in the plant's traced
    kernel (a channel no fault acts on is folded out: `hydftc.plant.kernels`), so that every
    episode of a robot runs one kernel, compiled once, whatever faults it draws. A channel at
    its identity value adds zero or multiplies by one: the arithmetic is exact
    (docs/assumptions.md A196).
    """
    first = {"actuator": robot.valve_actuators[0].name, "onset": 0.0, "profile": "step"}
    return [
        {"type": "internal_leakage", **first, "magnitude": 0.0},
        {"type": "external_leakage", **first, "chamber": "both", "magnitude": 0.0},
        {"type": "supply_pressure_drop", **first, "magnitude": 0.0},
        {"type": "valve_gain_loss", **first, "magnitude": 1.0},  # the remaining factor
        {"type": "valve_bias", **first, "magnitude": 0.0},
    ]
