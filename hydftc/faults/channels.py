"""Where faults act: the plant's and the sensors' fault channels, declared once.

A fault type maps each fault onto one or more *effects*, each adding its time-varying value to one
row of one channel. Channels are the few places in the plant and the measurement where a fault
can act; several effects on one channel row compose (`Channel.compose`).

Plant channels (rows: actuators) are time terms of the plant derivative
(`hydftc.plant.dynamics`): internal leakage C_t [m^3/(s sqrt(Pa))] (eq. 7), external leakage of
the cap and rod chambers to tank C_e [m^3/(s sqrt(Pa))], supply-pressure drop [Pa], flow-gain
loss [-] (the valve gain is multiplied by prod(1 - loss)), spool null bias [V], and the supply
model's pump wear (lost fraction of the pump's flow [-], as the gain loss) and relief valve stuck
open (its opening [-], `hydftc.actuators.supply`). A plant channel
no fault acts on is folded out of the generated derivative kernel, so an unused channel costs
nothing.

Sensor channels (rows: the measurement vector y = [q (n), P1 (n_v), P2 (n_v), Ps (n_v)], Ps
the supply-pressure sensors a robot may declare, NaN where it declares none) act in the closed
loop's measurement: y = (1 + gain error) x + offset + noise std * N(0, 1), or the value held at
the last sample before a stuck-at fault.
"""

from __future__ import annotations

from typing import NamedTuple

COMPOSE_ADD = 0  # values add; identity 0
COMPOSE_LOSS = 1  # factors (1 - value) multiply; identity 1 (the channel holds the product)
COMPOSE_ANY = 2  # any active value sets the row (stuck-at); identity 0

DOMAIN_PLANT = 0
DOMAIN_SENSOR = 1


class Channel(NamedTuple):
    """One place a fault can act.

    Attributes:
        name: Channel name (records, messages).
        domain: DOMAIN_PLANT (a time term of the plant derivative, one row per actuator) or
            DOMAIN_SENSOR (the measurement, one row per entry of y = [q, P1, P2, Ps]).
        compose: How the values of several effects on one row combine (COMPOSE_*).
        unit: Unit of an effect's value on this channel.
    """

    name: str
    domain: int
    compose: int
    unit: str


CHANNELS: tuple[Channel, ...] = (
    Channel("internal_leakage", DOMAIN_PLANT, COMPOSE_ADD, "m^3/(s sqrt(Pa))"),
    Channel("external_leakage_cap", DOMAIN_PLANT, COMPOSE_ADD, "m^3/(s sqrt(Pa))"),
    Channel("external_leakage_rod", DOMAIN_PLANT, COMPOSE_ADD, "m^3/(s sqrt(Pa))"),
    Channel("supply_drop", DOMAIN_PLANT, COMPOSE_ADD, "Pa"),
    Channel("valve_gain_loss", DOMAIN_PLANT, COMPOSE_LOSS, "-"),
    Channel("valve_bias", DOMAIN_PLANT, COMPOSE_ADD, "V"),
    Channel("pump_wear", DOMAIN_PLANT, COMPOSE_LOSS, "-"),
    Channel("relief_stuck_open", DOMAIN_PLANT, COMPOSE_ADD, "-"),
    Channel("sensor_offset", DOMAIN_SENSOR, COMPOSE_ADD, "rad, m or Pa"),
    Channel("sensor_gain_error", DOMAIN_SENSOR, COMPOSE_ADD, "-"),
    Channel("sensor_noise", DOMAIN_SENSOR, COMPOSE_ADD, "rad, m or Pa (std)"),
    Channel("sensor_stuck", DOMAIN_SENSOR, COMPOSE_ANY, "-"),
)
CHANNEL_CODES = {channel.name: code for code, channel in enumerate(CHANNELS)}
PLANT_CHANNELS = tuple(c for c in CHANNELS if c.domain == DOMAIN_PLANT)
N_PLANT_CHANNELS = len(PLANT_CHANNELS)
N_SENSOR_CHANNELS = len(CHANNELS) - N_PLANT_CHANNELS

# Codes the compiled code reads (plant channels first, in CHANNELS order; tested).
INTERNAL_LEAKAGE = 0
EXTERNAL_LEAKAGE_CAP = 1
EXTERNAL_LEAKAGE_ROD = 2
SUPPLY_DROP = 3
VALVE_GAIN_LOSS = 4
VALVE_BIAS = 5
PUMP_WEAR = 6  # rows: the valves of the supply; the supply model reads its first valve's
RELIEF_STUCK_OPEN = 7
SENSOR_OFFSET = 8
SENSOR_GAIN_ERROR = 9
SENSOR_NOISE = 10
SENSOR_STUCK = 11


def identity(code: int) -> float:
    """The value of a channel row no effect acts on (0, or 1 for a product of factors)."""
    return 1.0 if CHANNELS[code].compose == COMPOSE_LOSS else 0.0
