"""The structural isolability table (hydftc.diagnosers.isolability)."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.diagnosers.isolability import (
    Fault,
    isolability,
    isolable_types,
    markdown,
    reference_motion,
    signature,
    structure,
)


def _rows(rows):
    return {r.fault.label: r for r in rows}


def test_leg_with_both_directions_and_a_known_load(leg):
    rows = _rows(isolability(leg, [True, True]))
    assert len(rows) == 2 * 8 + 1 and all(r.detectable for r in rows.values())
    knee = rows["internal_leakage knee_cylinder"]
    assert knee.confused == () and "r_sum" in knee.reason
    assert "r_sum" not in knee.signature  # internal leakage cancels in r_A + r_B
    # the notes' analysis: with both directions every one of the seven types is isolable
    assert all(r.confused == () for r in rows.values())
    assert isolable_types(list(rows.values())) == dict.fromkeys(
        ("internal_leakage", "external_leakage", "valve_gain_loss", "valve_bias",
         "pressure_sensor", "position_sensor", "supply_pressure_drop"), True)
    # a gain loss and a bias differ at the valve's null (mode 0) only
    assert "(A, B)" in rows["valve_gain_loss knee_cylinder"].signature
    assert "mode 0" in rows["valve_bias knee_cylinder"].reason


def test_a_joint_held_on_one_side_merges_gain_loss_and_bias(leg):
    rows = _rows(isolability(leg, [True, False]))
    assert rows["valve_gain_loss knee_cylinder"].confused == ("valve_bias knee_cylinder",)
    assert "never passes its null" in rows["valve_bias knee_cylinder"].reason
    assert rows["valve_gain_loss hip_cylinder"].confused == ()


def test_a_supply_sensor_adds_its_residual_and_its_own_faults(leg):
    plain = _rows(isolability(leg, [True, True], supply_sensor=False))
    sensed = _rows(isolability(leg, [True, True], supply_sensor=True))
    assert "supply_sensor knee_cylinder" not in plain
    assert sensed["supply_sensor knee_cylinder"].signature == "r_P knee_cylinder"
    assert sensed["supply_sensor knee_cylinder"].confused == ()
    assert "r_P hip_cylinder" in sensed["supply_pressure_drop supply main"].signature
    assert "r_P" not in plain["supply_pressure_drop supply main"].signature
    # with an unknown load the supply sensor separates no pressure-sensor fault from a leak
    blind = _rows(isolability(leg, [True, True], load_known=False, supply_sensor=True))
    assert blind["pressure_sensor knee_cylinder cap"].confused == (
        "external_leakage knee_cylinder cap",)


def test_the_leg_structure_reads_levers_and_coupling(leg):
    st = structure(leg, [True, True])
    np.testing.assert_array_equal(st.drives, np.eye(2, dtype=bool))  # one cylinder per joint
    assert st.coupled.all()  # M(q) and g(q) couple hip and knee
    assert st.supply_of == ("main", "main")


def test_one_valve_direction_on_its_own_supply_hides_a_supply_drop(leg):
    """The notes' (f_el, f_ps) pair: in mode A the supply feeds chamber 1 only."""
    st = structure(leg, [False, False])._replace(supply_of=("a", "b"))
    drop = signature(Fault("supply_pressure_drop", "supply a", ""), leg, st)
    leak = signature(Fault("external_leakage", "hip_cylinder cap", "hip_cylinder"), leg, st)
    assert drop == leak
    both = st._replace(modes=(("A", "B"), ("A",)))
    assert signature(Fault("supply_pressure_drop", "supply a", ""), leg, both) != signature(
        Fault("external_leakage", "hip_cylinder cap", "hip_cylinder"), leg, both)
    sensed = signature(Fault("supply_pressure_drop", "supply a", ""), leg, st,
                       supply_sensor=True)
    assert sensed != leak and ("r_P hip_cylinder", "") in sensed


def test_an_unknown_load_confuses_pressure_sensors_with_leaks(leg):
    rows = _rows(isolability(leg, [True, True], load_known=False))
    assert rows["pressure_sensor knee_cylinder cap"].confused == (
        "external_leakage knee_cylinder cap",)
    assert "position_sensor knee_fe" in rows["valve_bias knee_cylinder"].confused
    assert rows["internal_leakage knee_cylinder"].confused == ()


def test_reference_motion_and_the_markdown(leg):
    assert reference_motion(leg, [0.5, 0.0]) == (True, False)
    assert reference_motion(leg, 0.3) == (True, True)
    with pytest.raises(ConfigError, match="reference amplitude has 3 values"):
        reference_motion(leg, [1.0, 1.0, 1.0])
    text = markdown(leg, [True, False])
    assert "knee_cylinder: u > 0 only" in text
    # declared sensors: header and one row per fault; with a supply sensor: two more faults
    assert text.count("\n| ") == (2 * 8 + 1 + 1) + (2 * 9 + 1 + 1)


def test_a_waypoint_reference_moves_a_joint_both_ways_only_if_it_turns_back(leg):
    from hydftc.diagnosers.isolability import motion_of_config

    section = {"kind": "waypoints", "interpolation": "minimum_jerk", "waypoints": [
        {"time": 0.0, "position": [-0.2, 1.4]}, {"time": 1.0, "position": [0.1, 1.6]},
        {"time": 2.0, "position": [-0.3, 1.8]}]}  # hip out and back, knee one way
    config = {"reference": section, "simulation": {"duration": 3.0}}
    assert motion_of_config(leg, config) == (True, False)
