"""Differential IK with pink (hydftc.scenario.ik): closed forms of the 2-link HyQ leg, limits."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError, ModelError
from hydftc.scenario.ik import IkSettings, solve_positions

L1 = L2 = 0.35  # [m] upper and lower leg (robots/hyq_leg.urdf)
HIP_Z = -0.08  # [m] hip axis below the hip assembly's origin
RECOVERY_TOL = 1e-8  # [rad]: IkSettings' convergence of 1e-9 m over lever arms of ~0.1-0.7 m


def leg_foot(q):
    """The foot's world position (3,) [m] of the sagittal-plane closed form (x-z plane, y = 0)."""
    q1, q2 = q
    return np.array([-L1 * np.sin(q1) - L2 * np.sin(q1 + q2), 0.0,
                     HIP_Z - L1 * np.cos(q1) - L2 * np.cos(q1 + q2)])


def leg_ik(point):
    """The closed-form IK of the leg with the knee flexed (q2 > 0): (q1, q2) [rad]."""
    x, z = point[0], point[2] - HIP_Z
    q2 = np.arccos((x * x + z * z - L1 * L1 - L2 * L2) / (2 * L1 * L2))
    q1 = np.arctan2(-x, -z) - np.arctan2(L2 * np.sin(q2), L1 + L2 * np.cos(q2))
    return np.array([q1, q2])


def leg_poses(leg, count):
    """Seeded poses 0.1 rad inside the leg's joint limits (count, 2) [rad]."""
    rng = np.random.default_rng(23)
    return rng.uniform(leg.q_min + 0.1, leg.q_max - 0.1, size=(count, 2))


def test_the_closed_form_is_the_urdf_kinematics(leg):
    for q in leg_poses(leg, 5):
        assert np.allclose(leg.frame_position("foot", q), leg_foot(q), atol=1e-12)


def test_ik_recovers_known_leg_poses(leg):
    poses = leg_poses(leg, 12)
    points = np.array([leg_foot(q) for q in poses])
    solution = solve_positions(leg, "foot", points, 0.5 * (leg.q_min + leg.q_max))
    assert np.allclose(solution.q, poses, atol=RECOVERY_TOL, rtol=0.0)
    assert np.allclose(solution.q, [leg_ik(p) for p in points], atol=RECOVERY_TOL, rtol=0.0)
    assert np.all(solution.residual < 1e-9)
    assert np.all(solution.iterations < IkSettings().max_iterations)


def test_out_of_plane_error_is_the_residual(leg):
    """The 2-DOF leg's Jacobian has no y row: the step is the damped least-squares one, the
    in-plane part converges and the residual is the point's distance to the plane."""
    poses = leg_poses(leg, 4)
    offsets = np.array([0.05, -0.02, 0.1, 0.0])  # [m] along y
    points = np.array([leg_foot(q) for q in poses]) + np.outer(offsets, [0.0, 1.0, 0.0])
    solution = solve_positions(leg, "foot", points, 0.5 * (leg.q_min + leg.q_max))
    assert np.allclose(solution.q, poses, atol=RECOVERY_TOL, rtol=0.0)
    assert np.allclose(solution.residual, np.abs(offsets), atol=1e-9, rtol=0.0)


def test_a_point_beyond_the_knee_limit_stops_at_the_limit(leg):
    """Foot 0.15 m from the hip axis needs q2 = 2 acos(0.15 / 0.7) = 2.71 rad > q_max 2.44."""
    point = np.array([0.0, 0.0, HIP_Z - 0.15])
    solution = solve_positions(leg, "foot", point[None], 0.5 * (leg.q_min + leg.q_max))
    q = solution.q[0]
    assert np.all(q >= leg.q_min - 1e-12) and np.all(q <= leg.q_max + 1e-12)
    assert q[1] == pytest.approx(leg.q_max[1], abs=1e-6)
    # the closest point with the knee at its limit: the circle of radius r(q2_max) about the hip
    reach = np.hypot(L1 + L2 * np.cos(leg.q_max[1]), L2 * np.sin(leg.q_max[1]))
    assert solution.residual[0] == pytest.approx(reach - 0.15, abs=1e-5)


def test_the_excavator_slew_unwraps_past_half_a_turn(excavator):
    """The slew (a continuous joint) goes from 0 to 1.5 turns: q is unwrapped and the frame
    reaches every point."""
    angles = np.linspace(0.0, 3 * np.pi, 25)
    poses = np.column_stack([angles, np.full(25, 0.3), np.full(25, -1.5), np.full(25, -0.6)])
    points = np.array([excavator.frame_position("bucket_tip", q) for q in poses])
    solution = solve_positions(excavator, "bucket_tip", points, poses[0])
    assert np.all(np.diff(solution.q[:, 0]) > 0.0)
    assert solution.q[-1, 0] == pytest.approx(3 * np.pi, abs=1e-6)
    assert np.all(solution.residual < 1e-9)
    reached = np.array([excavator.frame_position("bucket_tip", q) for q in solution.q])
    assert np.allclose(reached, points, atol=1e-9, rtol=0.0)


def test_the_slew_continues_from_a_start_beyond_half_a_turn(excavator):
    start = np.array([2 * np.pi + 0.5, 0.3, -1.5, -0.6])  # [rad]: one turn and 0.5 rad
    points = excavator.frame_position("bucket_tip", start)[None]
    solution = solve_positions(excavator, "bucket_tip", points, start)
    assert solution.q[0, 0] == pytest.approx(start[0], abs=1e-9)


def test_points_must_be_rows_of_three(leg):
    with pytest.raises(ConfigError, match=r"IK points must be finite rows of \(x, y, z\)"):
        solve_positions(leg, "foot", np.zeros((2, 2)), np.array([0.0, 1.0]))


def test_a_start_outside_the_limits_is_refused(leg):
    with pytest.raises(ConfigError, match=r"joint 'knee_fe' = 3 is outside its limits"):
        solve_positions(leg, "foot", np.zeros((1, 3)), np.array([0.0, 3.0]))


def test_an_unknown_frame_is_refused(leg):
    with pytest.raises(ModelError, match="unknown frame 'toe'"):
        solve_positions(leg, "toe", np.zeros((1, 3)), np.array([0.0, 1.0]))


@pytest.mark.parametrize(("name", "value", "allowed"), [
    ("max_iterations", 0, ">= 1"), ("convergence", 0.0, "> 0 m"),
    ("limit_gain", 1.5, r"in \(0, 1\]"),
])
def test_bad_settings_are_refused(name, value, allowed):
    with pytest.raises(ConfigError, match=f"IkSettings.{name} = {value}; allowed {allowed}"):
        IkSettings(**{name: value})
