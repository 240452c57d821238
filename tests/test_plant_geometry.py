"""Actuator coordinates and Jacobians (`hydftc.plant.geometry`) against finite differences."""

import numpy as np
import pytest

from hydftc.actuators.parameters import KIND_CYLINDER, KIND_ROTARY, cylinder_arrays
from hydftc.model import tree_dynamics as td
from hydftc.model.tree import export_tree
from hydftc.plant.geometry import actuator_geometry, valve_geometry
from hydftc.plant.parameters import pivot_frame_names

STEP = 1e-6  # central-difference step [rad]
FD_ATOL = 1e-8  # agreement of J_a with the central difference of c [m/rad]
SAMPLES = 10  # random positions per robot
ROBOTS = ["leg", "planar3", "planar3_rotary", "planar3_across", "planar3_machine"]


def random_positions(robot, rng):
    return rng.uniform(robot.range_min, robot.range_max)


class Geometry:
    """c(q) and J_a(q) of every cylinder of a robot from the kernel, as the plant computes them."""

    def __init__(self, robot):
        self.robot = robot
        names, self.base, self.rod, _ = pivot_frame_names(robot)
        self.tree = export_tree(robot.model, names)
        self.cyl = cylinder_arrays(robot)
        self.nf, self.n, self.n_a = len(names), robot.n, len(robot.all_actuators)

    def __call__(self, q):
        positions, jacobians = np.empty((self.nf, 3)), np.empty((self.nf, 3, self.n))
        td.frame_positions(self.tree, q, positions)
        td.frame_linear_jacobians(self.tree, q, jacobians)
        length, jacobian = np.full(self.n_a, np.nan), np.full((self.n_a, self.n), np.nan)
        actuator_geometry(self.cyl.kind, self.cyl.joint, self.base, self.rod, self.cyl.linkage,
                          q, positions, jacobians, length, jacobian)
        return length, jacobian


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_is_the_derivative_of_the_length(name, request):
    robot = request.getfixturevalue(name)
    geometry = Geometry(robot)
    rng = np.random.default_rng(42)
    for _ in range(SAMPLES):
        q = random_positions(robot, rng)
        _, jacobian = geometry(q)
        fd = np.empty_like(jacobian)
        for j in range(robot.n):
            dq = np.zeros(robot.n)
            dq[j] = STEP
            fd[:, j] = (geometry(q + dq)[0] - geometry(q - dq)[0]) / (2 * STEP)
        np.testing.assert_allclose(jacobian, fd, rtol=1e-6, atol=FD_ATOL)


@pytest.mark.parametrize("name", ROBOTS)
def test_lengths_are_the_robots_member_lengths(name, request):
    robot = request.getfixturevalue(name)
    geometry = Geometry(robot)
    rng = np.random.default_rng(43)
    kind, joint = geometry.cyl.kind, geometry.cyl.joint
    mid = 0.5 * (np.asarray(robot.range_min) + np.asarray(robot.range_max))
    for _ in range(SAMPLES):
        q = random_positions(robot, rng)
        length, jacobian = geometry(q)
        # The robot measures a rotary actuator from mid-range; the plant uses q itself.
        expected = robot.all_actuator_positions(q) + np.where(kind == KIND_ROTARY, mid[joint], 0.0)
        np.testing.assert_allclose(length, expected, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(jacobian, robot.all_actuator_jacobian(q), rtol=1e-10, atol=1e-13)


def test_leg_cylinder_length_is_the_pin_to_pin_distance(leg):
    geometry = Geometry(leg)
    q = np.array([0.1, -1.2])  # [rad]
    length, jacobian = geometry(q)
    assert np.all(geometry.cyl.kind == KIND_CYLINDER)
    for i, spec in enumerate(leg.all_actuators):
        gap = leg.frame_position(spec.rod_frame, q) - leg.frame_position(spec.base_frame, q)
        assert length[i] == pytest.approx(np.linalg.norm(gap), rel=1e-13)
    assert np.all(jacobian[np.arange(2), geometry.cyl.joint] != 0.0)


def test_a_rotary_actuator_is_its_joint_coordinate(planar3_rotary):
    geometry = Geometry(planar3_rotary)
    q = np.array([0.2, -0.3, 0.45])  # [rad]
    length, jacobian = geometry(q)
    (i,) = np.flatnonzero(geometry.cyl.kind == KIND_ROTARY)
    j = geometry.cyl.joint[i]
    assert length[i] == q[j]
    np.testing.assert_array_equal(jacobian[i], np.eye(3)[j])


def test_valve_geometry_copies_single_cylinders_and_weights_groups():
    valve_of = np.array([0, 1, 1, 2], dtype=np.int64)
    weight = np.array([1.0, 0.25, 0.75, 1.0])
    rng = np.random.default_rng(5)
    lengths, jacobians = rng.uniform(0.3, 0.6, 4), rng.normal(size=(4, 3))
    length, jacobian = np.full(3, np.nan), np.full((3, 3), np.nan)
    valve_geometry(valve_of, weight, lengths, jacobians, length, jacobian)
    np.testing.assert_array_equal(length[[0, 2]], lengths[[0, 3]])
    np.testing.assert_array_equal(jacobian[[0, 2]], jacobians[[0, 3]])
    assert length[1] == pytest.approx(0.25 * lengths[1] + 0.75 * lengths[2], rel=1e-15)
    np.testing.assert_allclose(jacobian[1], 0.25 * jacobians[1] + 0.75 * jacobians[2],
                               rtol=1e-15)


def test_valve_geometry_of_twin_cylinders_is_the_robots_per_valve_rows(planar3_twin):
    geometry = Geometry(planar3_twin)
    q = np.array([0.1, 0.2, -0.3])  # [rad]
    cyl_length, cyl_jacobian = geometry(q)
    n_v = len(planar3_twin.valve_actuators)
    length, jacobian = np.empty(n_v), np.empty((n_v, 3))
    valve_geometry(np.array(planar3_twin.valve_groups.valve_of, dtype=np.int64),
                   np.array(planar3_twin.valve_groups.weight), cyl_length, cyl_jacobian, length,
                   jacobian)
    np.testing.assert_allclose(length, planar3_twin.valve_positions(q), rtol=1e-12)
    np.testing.assert_allclose(jacobian, planar3_twin.valve_jacobian(q), rtol=1e-10,
                               atol=1e-13)
