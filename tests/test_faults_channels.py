"""Where faults act (`hydftc.faults.channels`): channel codes, domains and identities."""

import pytest

from hydftc.faults.channels import (
    CHANNEL_CODES,
    CHANNELS,
    COMPOSE_ANY,
    COMPOSE_LOSS,
    DOMAIN_PLANT,
    DOMAIN_SENSOR,
    INTERNAL_LEAKAGE,
    N_PLANT_CHANNELS,
    N_SENSOR_CHANNELS,
    PLANT_CHANNELS,
    VALVE_GAIN_LOSS,
    identity,
)


def test_channel_codes_match_the_constants():
    assert CHANNEL_CODES["internal_leakage"] == INTERNAL_LEAKAGE
    assert CHANNEL_CODES["valve_gain_loss"] == VALVE_GAIN_LOSS
    assert all(c.domain == 0 for c in CHANNELS[:N_PLANT_CHANNELS])
    assert all(c.domain == 1 for c in CHANNELS[N_PLANT_CHANNELS:])


def test_every_code_constant_is_its_channels_position():
    from hydftc.faults import channels

    for code, channel in enumerate(CHANNELS):
        assert getattr(channels, channel.name.upper()) == code == CHANNEL_CODES[channel.name]
    assert len(CHANNEL_CODES) == len(CHANNELS)  # names are unique


def test_plant_channels_come_first():
    assert PLANT_CHANNELS == CHANNELS[:N_PLANT_CHANNELS]
    assert N_PLANT_CHANNELS + N_SENSOR_CHANNELS == len(CHANNELS)
    assert {c.domain for c in CHANNELS} == {DOMAIN_PLANT, DOMAIN_SENSOR}


@pytest.mark.parametrize("channel", CHANNELS, ids=lambda c: c.name)
def test_identity_is_the_value_no_effect_changes(channel):
    code = CHANNEL_CODES[channel.name]
    assert identity(code) == (1.0 if channel.compose == COMPOSE_LOSS else 0.0)
    assert channel.unit


def test_only_the_gain_and_pump_losses_multiply_and_only_stuck_holds():
    assert [c.name for c in CHANNELS if c.compose == COMPOSE_LOSS] == ["valve_gain_loss",
                                                                       "pump_wear"]
    assert [c.name for c in CHANNELS if c.compose == COMPOSE_ANY] == ["sensor_stuck"]
