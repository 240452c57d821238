"""Assembling a plant description from a loaded robot (`hydftc.plant.build`)."""

import numpy as np
import pytest

from hydftc.actuators.parameters import actuator_arrays, cylinder_arrays
from hydftc.actuators.valve import ideal_valves
from hydftc.model import tree_dynamics as td
from hydftc.plant.build import build_plant
from hydftc.plant.parameters import pivot_frame_names


def test_the_leg_plant_holds_the_robot_its_arrays_and_the_pivot_frames(leg, quiet_disturbances):
    arrays, dist = actuator_arrays(leg), quiet_disturbances(leg)
    plant = build_plant(leg, arrays, dist)
    names, base, rod, end_effector = pivot_frame_names(leg)
    assert plant.actuators is arrays and plant.disturbances is dist
    assert plant.cylinders is arrays  # one cylinder per valve: the same arrays
    np.testing.assert_array_equal(plant.base_frame, base)
    np.testing.assert_array_equal(plant.rod_frame, rod)
    assert plant.end_effector_frame == end_effector
    assert plant.tree.frame_joint.shape == (len(names),)
    np.testing.assert_array_equal(plant.valve_of, [0, 1])
    np.testing.assert_array_equal(plant.valve_weight, [1.0, 1.0])
    for got, ideal in zip(plant.valve, ideal_valves(2), strict=True):
        np.testing.assert_array_equal(got, ideal)
    assert (plant.orifice_transition, plant.pressure_tolerance, plant.stop_at_limit) == (
        1.0e4, 4.0e6, False)


def test_the_end_effector_frame_is_at_the_robots_end_effector(leg, quiet_disturbances):
    plant = build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg))
    q = np.array([0.3, -1.0])  # [rad]
    positions = np.empty((plant.tree.frame_joint.shape[0], 3))
    td.frame_positions(plant.tree, q, positions)
    np.testing.assert_allclose(positions[plant.end_effector_frame],
                               leg.frame_position(leg.end_effector, q), rtol=1e-12, atol=1e-14)


def test_mass_scale_scales_the_mass_matrix(leg, quiet_disturbances):
    arrays, dist = actuator_arrays(leg), quiet_disturbances(leg)
    plain = build_plant(leg, arrays, dist)
    doubled = build_plant(leg, arrays, dist, mass_scale=[2.0, 2.0])
    q = np.array([0.2, -0.8])  # [rad]
    M1, M2 = np.empty((2, 2)), np.empty((2, 2))
    td.mass_matrix(plain.tree, q, M1)
    td.mass_matrix(doubled.tree, q, M2)
    np.testing.assert_allclose(M2, 2.0 * M1, rtol=1e-13)
    np.testing.assert_allclose(M1, leg.mass_matrix(q), rtol=1e-10)


def test_a_valve_group_plant_packs_every_cylinder(planar3_twin, quiet_disturbances):
    arrays = actuator_arrays(planar3_twin)
    plant = build_plant(planar3_twin, arrays, quiet_disturbances(planar3_twin),
                        orifice_transition=2e4, pressure_tolerance=1e6, stop_at_limit=1)
    n_a, n_v = len(planar3_twin.all_actuators), len(planar3_twin.valve_actuators)
    assert n_a > n_v
    assert plant.cylinders.area_cap.shape == (n_a,) and plant.actuators is arrays
    np.testing.assert_array_equal(plant.cylinders.area_cap, cylinder_arrays(planar3_twin).area_cap)
    np.testing.assert_array_equal(plant.valve_of, planar3_twin.valve_groups.valve_of)
    assert plant.valve_weight.sum() == pytest.approx(n_v)
    assert plant.stop_at_limit is True and plant.orifice_transition == 2e4


def test_given_valve_dynamics_are_kept(leg, quiet_disturbances):
    valves = ideal_valves(2)._replace(second_order=True)
    plant = build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg), valves=valves)
    assert plant.valve is valves
