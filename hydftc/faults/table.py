"""The parsed faults as arrays for the compiled loop, and their values at time t.

`fault_table(faults, robot)` turns the parsed `[[faults]]` list into one row per effect
(`FaultTable`). The compiled code evaluates it: `plant_fault_terms` fills the plant channels
(time terms of the plant derivative), `apply_sensor_faults` corrupts the measurement, and
`record_fault_values` writes each fault's value for the record.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.core.errors import ConfigError
from hydftc.faults.base import Effect, Fault
from hydftc.faults.channels import (
    CHANNEL_CODES,
    CHANNELS,
    COMPOSE_ANY,
    COMPOSE_LOSS,
    DOMAIN_SENSOR,
    N_PLANT_CHANNELS,
    SENSOR_GAIN_ERROR,
    SENSOR_NOISE,
    SENSOR_OFFSET,
    SENSOR_STUCK,
    identity,
)
from hydftc.model.robot import Robot
from hydftc.scenario.profiles import PROFILE_CODES, profile_value

PROFILE_INTERMITTENT = PROFILE_CODES["intermittent"]
PROFILE_DRIFT = PROFILE_CODES["drift"]
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)  # splitmix64 constants (Steele, Lea, Flood 2014)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


class FaultTable(NamedTuple):
    """One row per effect of the scenario's faults (shape (E,) each), plus channel constants.

    Attributes:
        channel: Channel code (`hydftc.faults.channels`).
        row: Actuator index (plant channels) or index in y = [q, P1, P2, Ps] (sensor channels).
        fault: Index k of the ``faults[k]`` entry the effect belongs to.
        kind: Profile code (`hydftc.scenario.profiles`, plus intermittent and drift).
        onset: Onset [s].
        magnitude: Value at profile 1 [channel unit] (drift: per second).
        rate: Exponential rate, or 1 / ramp duration [1/s].
        period: Intermittent period [s].
        duty: Intermittent duty cycle [-].
        seed: Seed of the intermittent on-phases.
        compose: How each channel combines its effects (C,) (`hydftc.faults.channels`).
        identity: Value of a channel row without effects (C,).
        sensor_effects: Number of effects on sensor channels (0: the measurement is exact).
    """

    channel: np.ndarray
    row: np.ndarray
    fault: np.ndarray
    kind: np.ndarray
    onset: np.ndarray
    magnitude: np.ndarray
    rate: np.ndarray
    period: np.ndarray
    duty: np.ndarray
    seed: np.ndarray
    compose: np.ndarray
    identity: np.ndarray
    sensor_effects: int


def _rows(robot: Robot, code: int) -> int:
    """Number of rows of a channel: valves, or the n + 3n_v entries of y = [q, P1, P2, Ps]."""
    n_v = len(robot.valve_actuators)
    return robot.n + 3 * n_v if CHANNELS[code].domain == DOMAIN_SENSOR else n_v


def fault_table(faults: Sequence[Fault], robot: Robot, types) -> FaultTable:
    """The effects of `faults` on `robot` as arrays; `types` is the fault-type registry.

    Raises:
        ConfigError: If a fault names a target the robot does not have (from the type's
            `effects`), naming the ``faults[k]`` entry, the field and what is allowed.
    """
    rows: list[tuple[Fault, Effect]] = []
    for fault in faults:
        for effect in types.get(fault.type).effects(fault, robot):
            code = CHANNEL_CODES[effect.channel]
            if not 0 <= effect.row < _rows(robot, code):
                raise ConfigError(f"{fault.label}: effect row {effect.row} outside channel "
                                  f"{effect.channel!r} of {robot.name}")
            rows.append((fault, effect))
    codes = [CHANNEL_CODES[e.channel] for _, e in rows]

    def column(values, dtype=float) -> np.ndarray:
        return np.array(list(values), dtype=dtype)

    return FaultTable(
        channel=column(codes, np.int64),
        row=column((e.row for _, e in rows), np.int64),
        fault=column((f.index for f, _ in rows), np.int64),
        kind=column((PROFILE_DRIFT if e.drift else PROFILE_CODES[f.profile] for f, e in rows),
                    np.int64),
        onset=column(f.onset for f, _ in rows),
        magnitude=column(e.magnitude for _, e in rows),
        rate=column(1.0 / f.duration if f.profile == "ramp" else f.rate for f, _ in rows),
        period=column(f.period for f, _ in rows),
        duty=column(f.duty for f, _ in rows),
        seed=column((f.seed for f, _ in rows), np.int64),
        compose=column((c.compose for c in CHANNELS), np.int64),
        identity=column(identity(code) for code in range(len(CHANNELS))),
        sensor_effects=sum(code >= N_PLANT_CHANNELS for code in codes),
    )


def quiet_table(table: FaultTable) -> FaultTable:
    """The same effects with zero magnitude: same layout (and kernels), no fault acting."""
    return table._replace(magnitude=np.zeros_like(table.magnitude))


def active_plant_channels(table: FaultTable) -> np.ndarray:
    """Whether any effect acts on each plant channel (N_PLANT_CHANNELS,) [bool]."""
    active = np.zeros(N_PLANT_CHANNELS, dtype=bool)
    active[table.channel[table.channel < N_PLANT_CHANNELS]] = True
    return active


# --- compiled evaluation ----------------------------------------------------------------------


@per_sample_inline
def unit_hash(seed: int, k: int) -> float:
    """A uniform number in [0, 1) from (seed, k): splitmix64, stateless and reproducible."""
    z = np.uint64(seed) * _GOLDEN + np.uint64(k) + _GOLDEN
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    z = z ^ (z >> np.uint64(31))
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@per_sample_inline
def intermittent_on(onset: float, period: float, duty: float, seed: int, t: float) -> bool:
    """Whether an intermittent fault is on at t: on for duty * period once per period.

    In period k after onset, the on-interval starts at a seeded random offset, uniform in
    [0, (1 - duty) period), so the duty cycle is exact and the pattern irregular.
    """
    if t < onset:
        return False
    elapsed = t - onset
    k = int(np.floor(elapsed / period))
    start = unit_hash(seed, k) * (1.0 - duty) * period
    within = elapsed - k * period
    return start <= within < start + duty * period


@per_sample_inline
def effect_value(table: FaultTable, e: int, t: float) -> float:
    """Value of effect e at t [channel unit]: its magnitude times its profile."""
    kind = table.kind[e]
    onset = table.onset[e]
    if kind == PROFILE_INTERMITTENT:
        on = intermittent_on(onset, table.period[e], table.duty[e], table.seed[e], t)
        return table.magnitude[e] if on else 0.0
    if kind == PROFILE_DRIFT:
        return table.magnitude[e] * (t - onset) if t >= onset else 0.0
    return profile_value(kind, onset, table.magnitude[e], table.rate[e], t)


@per_sample_inline
def _compose(table: FaultTable, code: int, current: float, value: float) -> float:
    """A channel row's value after one more effect of `value`."""
    mode = table.compose[code]
    if mode == COMPOSE_LOSS:
        return current * (1.0 - value)
    if mode == COMPOSE_ANY:
        return 1.0 if value != 0.0 else current
    return current + value


@per_sample
def plant_fault_terms(table: FaultTable, t: float, out: np.ndarray) -> None:
    """The plant channels at t into out (N_PLANT_CHANNELS, n_actuators)."""
    for c in range(out.shape[0]):
        for i in range(out.shape[1]):
            out[c, i] = table.identity[c]
    for e in range(table.channel.shape[0]):
        code = table.channel[e]
        if code < N_PLANT_CHANNELS:
            row = table.row[e]
            out[code, row] = _compose(table, code, out[code, row], effect_value(table, e, t))


@per_sample
def channel_value(table: FaultTable, code: int, row: int, t: float) -> float:
    """One channel row's value at t (its effects composed)."""
    value = table.identity[code]
    for e in range(table.channel.shape[0]):
        if table.channel[e] == code and table.row[e] == row:
            value = _compose(table, code, value, effect_value(table, e, t))
    return value


@per_sample
def apply_sensor_faults(table: FaultTable, t: float, held: np.ndarray, y: np.ndarray) -> None:
    """Corrupt the measurement y = [q, P1, P2, Ps] (n + 3n_v,) in place by the sensor faults at t.

    y = (1 + gain error) y + offset + noise std * N(0, 1) (numba's seeded generator), or the
    value held from the last sample before a stuck-at fault; held (n + 3n_v,) is that memory.
    A row no sensor measures (NaN: Ps of a valve without a supply sensor) stays NaN.
    """
    if table.sensor_effects == 0:
        return
    for r in range(y.shape[0]):
        # the four sensor channels of row r in one pass over the effects (as `channel_value`
        # composes each: same order, same result; one compiled copy of the profiles)
        offset = table.identity[SENSOR_OFFSET]
        gain = table.identity[SENSOR_GAIN_ERROR]
        noise = table.identity[SENSOR_NOISE]
        stuck = table.identity[SENSOR_STUCK]
        for e in range(table.channel.shape[0]):
            code = table.channel[e]
            if table.row[e] != r or code < N_PLANT_CHANNELS:
                continue
            value = effect_value(table, e, t)
            if code == SENSOR_OFFSET:
                offset = _compose(table, code, offset, value)
            elif code == SENSOR_GAIN_ERROR:
                gain = _compose(table, code, gain, value)
            elif code == SENSOR_NOISE:
                noise = _compose(table, code, noise, value)
            elif code == SENSOR_STUCK:
                stuck = _compose(table, code, stuck, value)
        if stuck != 0.0:
            y[r] = held[r]
            continue
        y[r] = (1.0 + gain) * y[r] + offset
        if noise > 0.0:
            y[r] += noise * np.random.normal()
        held[r] = y[r]


@per_sample
def record_fault_values(table: FaultTable, t: float, out: np.ndarray) -> None:
    """Each fault's value at t into out (F,) [the unit of its first effect's channel]."""
    for e in range(table.channel.shape[0]):
        out[table.fault[e]] = effect_value(table, e, t)
