"""What a fault type declares, and what a parsed fault is.

A fault type is declared once (`FaultType`): its name, its own validated parameters (a schema of
`hydftc.core.schema.Field`s: units and bounds), the unit and bounds of its magnitude, `effects`,
the few lines saying where it acts: which channel rows (`hydftc.faults.channels`) it drives with
which value, and `unit`, the unit of that value (the record's ``fault[...]`` column). Register
it in `hydftc.faults.fault_types`; the config, the plant, the measurement, the records, the
metrics and the figures then know it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from hydftc.core.errors import ConfigError
from hydftc.core.schema import Field
from hydftc.faults.channels import CHANNEL_CODES
from hydftc.model.robot import Robot


@dataclass(frozen=True)
class Effect:
    """One channel row a fault drives.

    Attributes:
        channel: Channel name (`hydftc.faults.channels.CHANNELS`).
        row: Actuator index (plant channels) or index in y = [q, P1, P2, Ps] (sensor channels).
        magnitude: Value on the channel when the fault's profile is at 1 [channel unit].
        drift: Whether the value grows as magnitude * (t - onset) (magnitude per second) instead
            of following the fault's profile.
    """

    channel: str
    row: int
    magnitude: float
    drift: bool = False

    def __post_init__(self) -> None:
        if self.channel not in CHANNEL_CODES:
            raise ConfigError(
                f"effect on unknown channel {self.channel!r}; channels: {', '.join(CHANNEL_CODES)}"
            )


@dataclass(frozen=True)
class Fault:
    """One parsed `[[faults]]` entry: its type, target, profile and parameters.

    Attributes:
        index: Position k in the config's fault list (``faults[k]``).
        type: Fault type name.
        target: What it acts on, for people: "hip_cylinder", "hip_cylinder cap", "supply main".
        profile: "step", "ramp", "exponential" or "intermittent".
        onset: Onset [s].
        magnitude: Size, in the unit of the type's magnitude field.
        rate: Exponential rate [1/s].
        duration: Ramp duration [s].
        period: Intermittent period [s].
        duty: Intermittent duty cycle (0, 1] [-].
        seed: Seed of the intermittent on-phase within each period.
        parameters: The whole resolved entry (type-specific fields included).
    """

    index: int
    type: str
    target: str
    profile: str
    onset: float
    magnitude: float
    rate: float
    duration: float
    period: float
    duty: float
    seed: int
    parameters: Mapping[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """E.g. "faults[0] internal_leakage hip_cylinder"."""
        return f"faults[{self.index}] {self.type} {self.target}"

    def fail(self, key: str, allowed: str) -> ConfigError:
        """The one-line error for this entry's field `key` (the config file is prefixed later)."""
        return ConfigError(
            f"faults[{self.index}].{key} = {self.parameters.get(key)!r} (type {self.type!r}) "
            f"is not allowed; {allowed}"
        )


EffectsFunction = Callable[[Fault, Robot], tuple[Effect, ...]]
TargetFunction = Callable[[Mapping[str, Any]], str]
UnitFunction = Callable[[Mapping[str, Any]], str]


@dataclass(frozen=True)
class FaultType:
    """The declaration of one kind of fault.

    Attributes:
        name: Type name, the value of ``faults[k].type`` (a Python identifier).
        description: One line for people (listings, reports).
        magnitude: Unit and bounds of ``faults[k].magnitude`` (its default: None for required).
        parameters: The type's own fields (targets, modes, chambers), validated like every
            config field.
        effects: Where it acts: (fault, robot) -> the effects; raises `Fault.fail` for a target
            the robot does not have.
        target: The human-readable target of a resolved entry (records, figures).
        leakage: Whether the paper's leakage detector (26) is meant to raise an alarm for it
            (an alarm for any other type is a misdiagnosis).
        unit: Unit of the fault's value, the value its effects put on their channel rows
            and the record keeps (``record/fault_value``, the ``fault[...]`` columns of
            `to_pandas`): its magnitude's unit where an effect is the magnitude times the
            profile, else the channel's (a pump wear given as a fraction of P_s acts as a
            supply drop in "Pa"; a sensor drift given in rad/s offsets by "rad"). A string, or
            a function of the resolved entry where the modes differ (a pressure sensor's bias
            in "Pa", its gain error "-"). Required to register the type.
    """

    name: str
    description: str
    magnitude: Field
    parameters: Mapping[str, Field]
    effects: EffectsFunction
    target: TargetFunction
    leakage: bool = False
    unit: str | UnitFunction | None = None

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ConfigError(f"fault type name {self.name!r} must be a Python identifier")

    def value_unit(self, entry: Mapping[str, Any]) -> str:
        """The unit of the value of a resolved ``[[faults]]`` entry of this type ("" if none)."""
        unit = self.unit(entry) if callable(self.unit) else self.unit
        return unit or ""
