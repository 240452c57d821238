"""Actuator parameters packed as arrays (`hydftc.actuators.parameters`)."""

import numpy as np
import pytest

from hydftc.actuators.parameters import (
    KIND_CYLINDER,
    KIND_LINKAGE,
    KIND_ROTARY,
    ActuatorArrays,
    actuator_arrays,
    cylinder_arrays,
)
from hydftc.model.linkage import LINKAGE_SIZE

ROBOTS = ["leg", "planar3", "planar3_rotary", "planar3_machine", "planar3_twin", "planar3_each"]


def test_leg_arrays_are_its_specs(leg):
    arrays = actuator_arrays(leg)
    for i, spec in enumerate(leg.valve_actuators):
        assert arrays.kind[i] == KIND_CYLINDER and arrays.joint[i] == spec.joint_index
        assert arrays.area_cap[i] == spec.area_cap and arrays.area_rod[i] == spec.area_rod
        assert arrays.valve_gain[i] == spec.flow_gain * spec.spool_gain
        assert arrays.bulk_modulus[i] == spec.bulk_modulus
        assert arrays.mid_length[i] == spec.mid_length
        assert arrays.stroke_min[i] == spec.retracted_length
        assert arrays.stroke_max[i] == spec.retracted_length + spec.stroke
        assert arrays.supply_pressure[i] == spec.supply_pressure
    np.testing.assert_array_equal(arrays.linkage, np.zeros((2, LINKAGE_SIZE)))
    np.testing.assert_array_equal(arrays.volume_gain, [1.0, 1.0])


def test_mismatch_scales_only_bulk_modulus_and_valve_gain(leg):
    nominal, scaled = actuator_arrays(leg), actuator_arrays(leg, bulk_modulus_scale=0.8,
                                                            valve_gain_scale=1.25)
    for name in ActuatorArrays._fields:
        factor = {"bulk_modulus": 0.8, "valve_gain": 1.25}.get(name, 1.0)
        np.testing.assert_array_equal(getattr(scaled, name), getattr(nominal, name) * factor
                                      if factor != 1.0 else getattr(nominal, name), err_msg=name)


@pytest.mark.parametrize("name", ROBOTS)
def test_arrays_have_one_contiguous_entry_per_valve_or_cylinder(name, request):
    robot = request.getfixturevalue(name)
    for arrays, m in ((actuator_arrays(robot), len(robot.valve_actuators)),
                      (cylinder_arrays(robot), len(robot.all_actuators))):
        for field, value in arrays._asdict().items():
            assert value.shape[0] == m and value.flags.c_contiguous, field
        assert arrays.kind.dtype == arrays.joint.dtype == np.int64
        assert arrays.linkage.shape == (m, LINKAGE_SIZE)


def test_rotary_motor_and_four_bar_kinds(planar3_rotary, planar3_machine):
    rotary = actuator_arrays(planar3_rotary)
    assert rotary.kind.tolist() == [KIND_CYLINDER, KIND_CYLINDER, KIND_ROTARY]
    q_min, q_max = np.asarray(planar3_rotary.q_min), np.asarray(planar3_rotary.q_max)
    assert (rotary.stroke_min[2], rotary.stroke_max[2]) == (q_min[2], q_max[2])
    assert rotary.mid_length[2] == pytest.approx(0.5 * (planar3_rotary.range_min[2]
                                                        + planar3_rotary.range_max[2]))
    machine = actuator_arrays(planar3_machine)  # a motor on j1, a four-bar on j3
    assert machine.kind.tolist() == [KIND_ROTARY, KIND_CYLINDER, KIND_LINKAGE]
    np.testing.assert_array_equal(machine.volume_gain, [0.0, 1.0, 1.0])
    assert np.all(machine.linkage[:2] == 0.0) and np.any(machine.linkage[2] != 0.0)


def test_a_valve_group_packs_per_valve_and_per_cylinder(planar3_twin):
    valves, cylinders = actuator_arrays(planar3_twin), cylinder_arrays(planar3_twin)
    assert (valves.kind.shape[0], cylinders.kind.shape[0]) == (3, 4)
    group = [k for k, v in enumerate(planar3_twin.valve_groups.valve_of) if v == 1]
    assert len(group) == 2
    np.testing.assert_allclose(valves.area_cap[1], cylinders.area_cap[group].sum(), rtol=1e-14)
    np.testing.assert_array_equal(cylinders.joint, [0, 1, 1, 2])


def test_continuous_motor_has_no_end_stops(planar3_continuous):
    arrays = actuator_arrays(planar3_continuous)
    assert (arrays.stroke_min[0], arrays.stroke_max[0]) == (-np.inf, np.inf)
    assert (arrays.end_stop_stiffness[0], arrays.end_stop_damping[0], arrays.mid_length[0]) == (
        0.0, 0.0, 0.0)
    assert np.all(np.isfinite(arrays.stroke_max[1:]))
