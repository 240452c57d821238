"""Task files (hydftc.simulation.task_file): the shipped examples reach, bad files are named."""

from pathlib import Path

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.scenario import UnreachablePointError
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config
from hydftc.simulation.task_file import TASK_SCHEMA, load_task, solve_task_file

CONFIGS = Path(__file__).parent.parent / "configs"
ROBOTS = Path(__file__).parent.parent / "robots"
EXAMPLES = ["excavator_dig_dump_task", "leg_swing_stance_task"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_the_shipped_tasks_reach_every_sample_within_the_joint_limits(name):
    solution = solve_task_file(CONFIGS / f"{name}.toml")
    trajectory, robot, path = solution.trajectory, solution.robot, solution.task.path
    assert trajectory.residual.max() < path.tolerance
    assert np.all(trajectory.q >= robot.q_min) and np.all(trajectory.q <= robot.q_max)
    assert np.all(np.abs(trajectory.speeds()) <= robot.model.velocityLimit)
    reached = np.array([robot.frame_position(path.frame, q) for q in trajectory.q])
    assert np.allclose(reached, trajectory.points, atol=path.tolerance, rtol=0.0)
    assert set(path.times) <= set(trajectory.times)


def write_task(tmp_path, task, csv=None, robot="hyq_leg.urdf"):
    """A task file in tmp_path with a [task] section of the given lines (and a path CSV)."""
    if csv is not None:
        (tmp_path / "path.csv").write_text(csv)
    file = tmp_path / "task.toml"
    file.write_text(f'[robot]\nurdf = "{ROBOTS / robot}"\n\n[task]\n' + "\n".join(task) + "\n")
    return file


FOOT = ['frame = "foot"', "tolerance = 1e-4"]


def test_inline_points_are_read(tmp_path):
    file = write_task(tmp_path, [*FOOT, "times = [0.0, 1.0]",
                                 "points = [[0.1, 0.0, -0.6], [-0.1, 0.0, -0.6]]"])
    solution = solve_task_file(file)
    assert np.allclose(solution.trajectory.points[:, 0], [0.1, -0.1])
    assert solution.trajectory.residual.max() < 1e-9


def test_csv_columns_may_come_in_any_order_and_comments_are_skipped(tmp_path):
    file = write_task(tmp_path, [*FOOT, 'path = "path.csv"'],
                      "# a comment\nz,x,y,time\n-0.6,0.1,0,0\n-0.6,-0.1,0,1\n")
    task = load_task(file)
    assert np.allclose(task.path.times, [0, 1])
    assert np.allclose(task.path.points[1], [-0.1, 0, -0.6])


@pytest.mark.parametrize(("lines", "csv", "match"), [
    ([*FOOT, 'path = "path.csv"'], "time,x,y\n0,0,0\n",
     r"path.csv: columns time,x,y; a path CSV has exactly the columns time,x,y,z"),
    ([*FOOT, 'path = "path.csv"'], "time,x,y,z\n0,0,0,a\n",
     r"path.csv: point 0: 0,0,0,a holds a value that is not a number"),
    ([*FOOT, 'path = "path.csv"'], "time,x,y,z\n0,0,0,-0.6\n2,0,0,-0.6\n1,0,0,-0.6\n",
     r"path.csv: point 2 \(t = 1 s\) is not after point 1 \(t = 2 s\)"),
    ([*FOOT, 'path = "path.csv"'], "time,x,y,z\n0,0,0\n", r"path.csv: point 0 has 3 values"),
    ([*FOOT, 'path = "path.csv"', "times = [0.0]", "points = [[0.0, 0.0, -0.6]]"], "",
     "needs either path .* or times and points, not both"),
    (FOOT, None, "needs either path"),
    ([*FOOT, "times = [0.0, 1.0]", "points = [[0.0, 0.0, -0.6]]"], None,
     "task.points has 1 points and task.times 2 times"),
    ([*FOOT, "times = [0.0]", "points = [[0.0, -0.6]]"], None,
     r"task.points\[0\] = \[0.0, -0.6\] must be \[x, y, z\] in m"),
    ([*FOOT, "tolerence = 1.0"], None, "unknown key task.tolerence; .*did you mean 'tolerance'"),
    (['frame = "foot"', "times = [0.0]", "points = [[0.0, 0.0, -0.6]]"], None,
     r"missing required key task.tolerance"),
])
def test_bad_task_files_are_one_line_naming_the_file(tmp_path, lines, csv, match):
    file = write_task(tmp_path, lines, csv)
    with pytest.raises(ConfigError, match=match) as caught:
        load_task(file)
    assert "\n" not in str(caught.value) and str(tmp_path) in str(caught.value)


def test_a_frame_the_robot_lacks_is_named_with_the_closest(tmp_path):
    file = write_task(tmp_path, ['frame = "foott"', "tolerance = 1e-4", "times = [0.0]",
                                 "points = [[0.0, 0.0, -0.6]]"])
    with pytest.raises(ConfigError, match=r"task.toml: task.frame = 'foott' is not a frame of "
                                          r"robot 'hyq_leg' \(hyq_leg.urdf\); did you mean 'foot'"):
        solve_task_file(file)


def test_a_start_of_the_wrong_length_is_refused(tmp_path):
    file = write_task(tmp_path, [*FOOT, "start = [0.0]", "times = [0.0]",
                                 "points = [[0.0, 0.0, -0.6]]"])
    with pytest.raises(ConfigError, match="task.start has 1 values; robot 'hyq_leg' has 2 joints"):
        solve_task_file(file)


def test_an_unreachable_point_names_the_csv_row(tmp_path):
    file = write_task(tmp_path, [*FOOT, 'path = "path.csv"'],
                      "time,x,y,z\n0,0.1,0,-0.6\n0.5,0.1,0,-1.5\n")
    with pytest.raises(UnreachablePointError, match=r"path.csv: point 1 \(t = 0.5 s\) .*"
                                                    r"tolerance 0.0001 m"):
        solve_task_file(file)


def test_the_guide_lists_every_task_key():
    page = (Path(__file__).parent.parent / "docs" / "guide" / "tasks.md").read_text()
    keys = [f"{table}.{key}" for table, fields in TASK_SCHEMA.items() for key in fields]
    assert [key for key in [*keys, "task.points"] if f"`{key}`" not in page] == []


def test_a_solved_task_runs_as_a_table_reference_in_the_compiled_loop(tmp_path):
    """The leg's swing-and-stance trajectory, as its CSV, drives bc2 in the compiled loop for 0.5 s.

    The first 0.5 s are stance: the foot pressed 10 mm into the floor of configs/leg_contact.toml
    (placed 10 mm above the stance line, A163). The loop's q_d passes through the table's samples
    (the spline interpolates them); bc2 tracks within 2 deg (measured 1.06 deg, hip, in the start-up
    transient); the floor carries k x 10 mm = 200 N less what the tracking error relieves.
    """
    trajectory = solve_task_file(CONFIGS / "leg_swing_stance_task.toml").trajectory
    table = tmp_path / "swing_stance.csv"
    table.write_text(trajectory.table_text())
    floor = -0.600 + 0.010  # [m] the stance line of leg_swing_stance_path.csv, plus 10 mm
    config = load_config("leg_contact", {
        "reference": {"kind": "table", "file": str(table)}, "simulation.duration": 0.5,
        "contact[0].point": [0.0, 0.0, floor], "faults": [],
        "metrics.healthy_window": [0.1, 0.5], "metrics.faulty_window": [0.1, 0.5],
        "metrics.transient_window": 0.1, "controller.detection_ignore_until": 0.1})
    trace = run_closed_loop(build_scenario(config), "bc2", "compiled").trace
    assert trace.time[-1] > 0.5 - 2 * config["simulation"]["record_period"]  # it ran to the end
    inside = trajectory.times <= trace.time[-1] + 1e-9  # the table's samples the run recorded
    samples = np.searchsorted(trace.time, trajectory.times[inside] - 1e-9)
    assert np.allclose(trace.time[samples], trajectory.times[inside], atol=1e-9, rtol=0.0)
    assert np.allclose(trace.desired[samples], trajectory.q[inside], atol=1e-9, rtol=0.0)
    assert np.degrees(np.abs(trace.error).max()) < 2.0
    stiffness = config["contact"][0]["stiffness"]
    assert trace.contact_force[-1, 2] == pytest.approx(stiffness * 0.010, rel=0.15)
