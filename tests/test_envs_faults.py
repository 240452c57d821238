"""Episode fault draws: seeded, on the robot's targets, within their sizes, valid configs."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.envs.faults import DEFAULT_SIZES, DEFAULT_TYPES, SENSOR_MODES, FaultDraw, draw_faults
from hydftc.faults import fault_table as make_table
from hydftc.faults import fault_types, parse_faults
from hydftc.simulation.config import resolve_faults


def test_a_seed_gives_one_draw(leg):
    draw = FaultDraw(count=3, onset=(1.0, 2.0))
    first = draw_faults(draw, leg, np.random.default_rng(5))
    assert first == draw_faults(draw, leg, np.random.default_rng(5))
    assert first != draw_faults(draw, leg, np.random.default_rng(6))


def test_every_type_draws_valid_faults_within_its_sizes(leg):
    rng = np.random.default_rng(0)
    for name in DEFAULT_TYPES:
        entries = draw_faults(FaultDraw(types=(name,), count=20, onset=(0.5, 1.5)), leg, rng)
        resolved = resolve_faults(entries)
        make_table(parse_faults(resolved), leg)  # targets exist on the leg (ConfigError if not)
        for entry in entries:
            assert entry["type"] == name and 0.5 <= entry["onset"] <= 1.5
            if entry.get("mode") == "stuck":
                assert "magnitude" not in entry
                continue
            key = f"{name}.{entry['mode']}" if "mode" in entry else name
            low, high = DEFAULT_SIZES[key]
            assert low <= entry["magnitude"] <= high
        modes = {e.get("mode") for e in entries}
        assert modes == set(SENSOR_MODES.get(name, (None,)))  # 20 draws reach every mode


def test_types_the_draw_cannot_set_up_are_refused_in_one_line():
    assert set(DEFAULT_TYPES) < set(fault_types.names())  # the supply model's are not drawn
    with pytest.raises(ConfigError, match=r"^FaultDraw\.types: 'pump_wear' is not drawn in "
                       r"episodes .*; allowed: internal_leakage, "):
        FaultDraw(types=("pump_wear",))


def test_sizes_replace_the_defaults(leg):
    draw = FaultDraw(types=("valve_bias",), count=5, sizes={"valve_bias": (0.1, 0.1)})
    entries = draw_faults(draw, leg, np.random.default_rng(1))
    assert [e["magnitude"] for e in entries] == [0.1] * 5
    assert draw_faults(FaultDraw(count=0), leg, np.random.default_rng(1)) == []


def test_bad_draws_name_the_field():
    with pytest.raises(ConfigError, match=r"FaultDraw.types: unknown fault type 'valve_bais'; "
                                          r"known: .*did you mean 'valve_bias'"):
        FaultDraw(types=("valve_bais",))
    with pytest.raises(ConfigError, match=r"FaultDraw.count = -1: a number of faults >= 0"):
        FaultDraw(count=-1)
    with pytest.raises(ConfigError, match=r"FaultDraw.sizes\['valve'\]"):
        FaultDraw(sizes={"valve": (0.0, 1.0)})
