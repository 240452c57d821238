"""The plant's arrays and their layouts (`hydftc.plant.parameters`)."""

import numpy as np
import pytest

from hydftc.actuators.parameters import actuator_arrays
from hydftc.actuators.valve import ValveDynamics
from hydftc.faults.channels import N_PLANT_CHANNELS
from hydftc.plant.build import build_plant
from hydftc.plant.parameters import (
    error_scale,
    joint_count,
    kinematics_layout,
    kinematics_shapes,
    layout_size,
    layout_views,
    make_workspace,
    pivot_frame_names,
    time_term_shapes,
)


def test_layout_covers_the_output_without_overlap():
    for n, n_a, k in ((1, 1, 0), (2, 2, 0), (5, 7, 0), (2, 2, 1), (3, 4, 2)):
        layout = kinematics_layout(n, n_a, contacts=k)
        starts = list(layout[:-1]) + [layout.size]
        sizes = [n * n, n, n, n * n, 3 * n, n_a, n_a * n, 3 * k, 3 * k * n]  # k contacts last
        assert [b - a for a, b in zip(starts[:-1], starts[1:], strict=True)] == sizes


def test_layout_offsets_follow_the_shapes_with_more_valves_than_joints():
    layout = kinematics_layout(3, 5, 4)
    shapes = kinematics_shapes(3, 5, 4)
    assert shapes["length"] == (4,) and shapes["jacobian"] == (4, 3)
    assert layout.size == layout_size(shapes) == 9 + 3 + 4 + 12 + 9 + 5 + 15
    assert kinematics_shapes(2, 2) == kinematics_shapes(2, 2, 2)


def test_layout_views_are_consecutive_views_of_the_buffer():
    shapes = {"a": (2, 3), "b": (4,), "c": (1, 1)}
    buffer = np.arange(float(layout_size(shapes)))
    views = layout_views(buffer, shapes)
    np.testing.assert_array_equal(views["a"], [[0, 1, 2], [3, 4, 5]])
    np.testing.assert_array_equal(views["b"], [6, 7, 8, 9])
    assert views["c"].shape == (1, 1) and views["c"][0, 0] == 10
    assert all(np.shares_memory(view, buffer) for view in views.values())
    views["b"][0] = -1.0
    assert buffer[6] == -1.0


def test_time_terms_hold_a_row_per_plant_fault_channel():
    assert time_term_shapes(3) == {"force": (3,), "plant_faults": (N_PLANT_CHANNELS, 3),
                                   "matched": (3,)}


def test_pivot_frames_of_the_leg(leg):
    names, base, rod, end_effector = pivot_frame_names(leg)
    assert names == ["hip_cylinder_base", "hip_cylinder_rod", "knee_cylinder_base",
                     "knee_cylinder_rod", leg.end_effector]
    np.testing.assert_array_equal(base, [0, 2])
    np.testing.assert_array_equal(rod, [1, 3])
    assert end_effector == 4 and base.dtype == rod.dtype == np.int64


def test_rotary_actuators_need_no_pivot_frames(planar3_rotary, planar3_machine):
    for robot in (planar3_rotary, planar3_machine):
        names, base, rod, end_effector = pivot_frame_names(robot)
        no_pins = [i for i, spec in enumerate(robot.all_actuators)
                   if spec.kind in ("rotary", "motor") or spec.linkage is not None]
        assert no_pins
        assert np.all(base[no_pins] == -1) and np.all(rod[no_pins] == -1)
        assert len(names) == 2 * (len(robot.all_actuators) - len(no_pins)) + 1
        assert names[end_effector] == robot.end_effector


def test_workspace_views_share_the_kinematics_and_time_terms(leg, quiet_disturbances):
    plant = build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg))
    work = make_workspace(plant)
    assert joint_count(plant) == 2
    assert work.kinematics.size == kinematics_layout(2, 2).size
    for name in ("mass", "bias", "length", "jacobian", "end_effector_jacobian",
                 "cylinder_length", "cylinder_jacobian"):
        assert np.shares_memory(getattr(work, name), work.kinematics), name
    for name in ("force", "plant_faults", "matched"):
        assert np.shares_memory(getattr(work, name), work.time_terms), name
    assert np.isnan(work.time_terms_at[0]) and work.slopes.shape == (4, 8)


def test_error_scale_is_one_for_motion_and_the_supply_for_pressures(leg, quiet_disturbances):
    arrays = actuator_arrays(leg)
    plant = build_plant(leg, arrays, quiet_disturbances(leg))
    ps = arrays.supply_pressure
    np.testing.assert_array_equal(error_scale(plant), [1, 1, 1, 1, ps[0], ps[1], ps[0], ps[1]])
    spools = ValveDynamics(True, np.full(2, 100.0), np.full(2, 0.7), np.zeros(2))
    scale = error_scale(plant._replace(valve=spools))
    np.testing.assert_array_equal(scale[8:], np.concatenate([arrays.u_max, 100.0 * arrays.u_max]))
    assert make_workspace(plant._replace(valve=spools)).stage.shape == (12,)


@pytest.mark.parametrize("n", [1, 4])
def test_kinematics_layout_sizes_grow_with_the_joints(n):
    assert kinematics_layout(n, n).size == 2 * n * n + 2 * n + 3 * n + n + n * n
