"""Tasks in the workspace (hydftc.scenario.task): paths, their samples, reach, the table."""

import io

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.scenario import JointTrajectory, UnreachablePointError, WorkspacePath, solve_task


def leg_path(leg, poses, tolerance=1e-6, **options):
    """A foot path through the feet of `poses` at t = 0, 1, 2, ... s."""
    points = [leg.frame_position("foot", q) for q in poses]
    return WorkspacePath("foot", np.arange(len(points), dtype=float), points, tolerance,
                         source="leg.csv", **options)


def test_times_must_increase(leg):
    with pytest.raises(ConfigError, match=r"leg.csv: point 2 \(t = 1 s\) is not after point 1 "
                                          r"\(t = 1 s\); times must increase strictly"):
        WorkspacePath("foot", [0.0, 1.0, 1.0], np.zeros((3, 3)), 1e-3, source="leg.csv")


@pytest.mark.parametrize(("times", "points", "tolerance", "match"), [
    ([0.0, 1.0], np.zeros((3, 3)), 1e-3, r"points must be 2 rows of \(x, y, z\)"),
    ([0.0, np.nan], np.zeros((2, 3)), 1e-3, "point 1: time is not finite"),
    ([0.0, 1.0], [[0, 0, 0], [0, np.inf, 0]], 1e-3, "point 1: point is not finite"),
    ([0.0], np.zeros((1, 3)), 0.0, r"tolerance = 0.0 m; allowed > 0 m"),
])
def test_bad_paths_are_refused(times, points, tolerance, match):
    with pytest.raises(ConfigError, match=match):
        WorkspacePath("foot", times, points, tolerance)


def test_samples_interpolate_linearly_and_keep_the_points():
    path = WorkspacePath("foot", [0.0, 0.25, 1.0], [[0, 0, 0], [1, 0, 0], [1, 0, 3]], 1e-3,
                         sample_period=0.1)
    samples = path.samples()
    assert np.allclose(samples.times, [0.0, 0.1, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9,
                                       1.0])
    assert np.allclose(samples.points[1], [0.4, 0, 0]) and np.allclose(samples.points[4],
                                                                       [1, 0, 0.2])
    assert list(samples.point_index) == [0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 2]


def test_solve_task_recovers_the_poses_and_writes_the_table(leg):
    poses = np.array([[-0.3, 1.0], [0.2, 1.8], [0.5, 0.6]])
    trajectory = solve_task(leg, leg_path(leg, poses))
    assert isinstance(trajectory, JointTrajectory)
    assert np.allclose(trajectory.q, poses, atol=1e-8, rtol=0.0)
    assert np.all(trajectory.residual < 1e-9)
    text = trajectory.table_text()
    assert text.splitlines()[0] == "time,hip_fe,knee_fe"
    table = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    assert np.allclose(table[:, 0], trajectory.times)
    assert np.allclose(table[:, 1:], trajectory.q, rtol=1e-11, atol=0.0)
    assert np.allclose(trajectory.speeds(), np.diff(trajectory.q, axis=0))


def test_a_point_out_of_reach_names_its_index_time_and_tolerance(leg):
    points = [leg.frame_position("foot", [0.0, 1.0]), [0.0, 0.0, -2.0]]
    path = WorkspacePath("foot", [0.0, 1.5], points, 1e-4, source="leg.csv")
    with pytest.raises(UnreachablePointError,
                       match=r"^leg.csv: point 1 \(t = 1.5 s\) at \(0, 0, -2\) m is out of reach "
                             r"of frame 'foot': IK residual 1.\d+ m > tolerance 0.0001 m "
                             r"\(1 of 2 samples out of reach\)$"):
        solve_task(leg, path)


def test_a_sample_out_of_reach_names_the_points_around_it(leg):
    """Both ends reachable with the knee at 2.3 rad, the chord between them passes closer to
    the hip than the knee's limit of 2.44 rad allows (0.83 r(2.3) = 0.237 m < r(2.44) = 0.240
    m at t = 0.25 s, r(q2) = 0.7 cos(q2 / 2))."""
    points = [leg.frame_position("foot", q) for q in ([-0.6, 2.3], [0.8, 2.3])]
    path = WorkspacePath("foot", [0.0, 1.0], points, 1e-4, sample_period=0.25, source="leg.csv")
    with pytest.raises(UnreachablePointError,
                       match=r"the sample at t = 0.25 s between points 0 and 1"):
        solve_task(leg, path)


def test_a_sample_at_a_point_time_up_to_round_off_is_the_point():
    path = WorkspacePath("foot", [0.0, 0.15, 0.3], np.zeros((3, 3)), 1e-3, sample_period=0.01)
    times = path.samples().times
    assert times.size == 31 and np.all(np.diff(times) > 0.009)
    assert 0.15 in times
