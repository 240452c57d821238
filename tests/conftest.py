"""Shared fixtures: the robots are loaded once per test session."""

from pathlib import Path

import numpy as np
import pytest

from hydftc.model import Robot, load_robot

TESTS_DIR = Path(__file__).parent
REPO_DIR = TESTS_DIR.parent
WARM_UP = {"simulation.duration": 0.01, "metrics.healthy_window": [0.0, 0.005],
           "metrics.faulty_window": [0.005, 0.01], "metrics.transient_window": 0.002}


def pytest_configure(config: pytest.Config) -> None:
    """With pytest-xdist workers, compile the closed loop once here, before they start.

    Otherwise every worker would compile the same loop side by side on a new machine (minutes
    each); done once in the controlling process, the workers load it from numba's disk cache.
    """
    if getattr(config.option, "numprocesses", None) and not hasattr(config, "workerinput"):
        from hydftc import build_scenario, load_config
        from hydftc.results.run_result import compile_once

        scenario = build_scenario(load_config(REPO_DIR / "configs" / "paper_fig.toml", WARM_UP))
        compile_once([scenario], ["proposed"], enabled=False)


@pytest.fixture(scope="session")
def robots_dir() -> Path:
    """The repository's robots/ directory (packaged robot descriptions)."""
    return REPO_DIR / "robots"


@pytest.fixture(scope="session")
def test_robots_dir() -> Path:
    """tests/robots/: robot descriptions used only by the tests."""
    return TESTS_DIR / "robots"


@pytest.fixture(scope="session")
def leg(robots_dir: Path) -> Robot:
    """The reduced HyQ leg (hip f/e, knee f/e)."""
    return load_robot(robots_dir / "hyq_leg.urdf")


@pytest.fixture(scope="session")
def planar3(test_robots_dir: Path) -> Robot:
    """A planar 3-DOF chain with three cylinders."""
    return load_robot(test_robots_dir / "planar3.urdf")


@pytest.fixture(scope="session")
def planar3_rotary(test_robots_dir: Path) -> Robot:
    """The planar 3-DOF chain with a rotary actuator on its third joint."""
    return load_robot(test_robots_dir / "planar3_rotary.urdf")


def _robot_fixture(folder: str, name: str, doc: str):
    """A session fixture `name` loading `name`.urdf from the folder fixture `folder`."""

    @pytest.fixture(scope="session", name=name)
    def fixture(request: pytest.FixtureRequest) -> Robot:
        return load_robot(request.getfixturevalue(folder) / f"{name}.urdf")

    fixture.__doc__ = doc
    return fixture


planar3_across = _robot_fixture(
    "test_robots_dir", "planar3_across", "The planar 3-DOF chain whose third cylinder spans j2, j3."
)
planar3_machine = _robot_fixture(
    "test_robots_dir", "planar3_machine", "The planar 3-DOF chain with a motor on j1 and a "
    "four-bar linkage on j3."
)


@pytest.fixture(scope="session")
def planar3_continuous(test_robots_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Robot:
    """planar3_machine with its motor's joint j1 continuous (no limits, no end stops)."""
    text = (test_robots_dir / "planar3_machine.urdf").read_text()
    joint, limit = ('<joint name="j1" type="revolute">',
                    '<limit lower="-1.0" upper="1.0" effort="500" velocity="10"/>')
    assert joint in text and limit in text
    text = text.replace(joint, joint.replace("revolute", "continuous"), 1)
    path = tmp_path_factory.mktemp("continuous") / "planar3_continuous.urdf"
    path.write_text(text.replace(limit, '<limit effort="500" velocity="10"/>', 1))
    return load_robot(path)


planar3_twin = _robot_fixture(
    "test_robots_dir", "planar3_twin", "planar3 with its second cylinder split into twin "
    "cylinders on one valve (its equivalent single cylinder is planar3's)."
)
planar3_each = _robot_fixture(
    "test_robots_dir", "planar3_each", "planar3_twin with a valve for each of its twin "
    "cylinders (n = 3 joints, n_v = 4 valves)."
)
excavator = _robot_fixture(
    "robots_dir", "excavator", "The 20 t excavator: slew motor, boom and stick cylinders, bucket "
    "through a four-bar."
)


def _fault_table(robot: Robot, *entries: dict):
    """The FaultTable of `robot` for config-like fault entries (defaults filled in)."""
    from hydftc.faults import fault_table, parse_faults

    return fault_table(parse_faults(entries), robot)


@pytest.fixture(scope="session")
def faults_table():
    """Factory: `faults_table(robot, {"type": ..., ...}, ...)` -> FaultTable."""
    return _fault_table


def _quiet_disturbances(robot: Robot, **changes):
    """Disturbances of `robot` with everything off; keyword arguments replace fields."""
    from hydftc.scenario import Disturbances

    n, n_v = robot.n, len(robot.valve_actuators)  # joints, valves
    fields = {
        "joint_viscous": np.zeros(n),
        "joint_coulomb": np.zeros(n),
        "joint_velocity_scale": 1.0,
        "actuator_viscous": np.zeros(len(robot.all_actuators)),
        "actuator_coulomb": np.zeros(len(robot.all_actuators)),
        "actuator_velocity_scale": 1.0,
        "force": np.zeros(3),
        "force_kind": 0,
        "force_onset": 0.0,
        "force_rate": 1.0,
        "matched_amplitude": np.zeros((n_v, 1)),
        "matched_omega": np.ones(1),
        "matched_phase": np.zeros(1),
        "matched_to_p1": np.zeros(n_v),
        "matched_to_p2": np.zeros(n_v),
        "faults": _fault_table(robot),
    }
    fields.update(changes)
    return Disturbances(**fields)


@pytest.fixture(scope="session")
def quiet_disturbances():
    """Factory: `quiet_disturbances(robot, **field_overrides)` -> Disturbances, all off."""
    return _quiet_disturbances


@pytest.fixture(scope="session")
def paper_config_path() -> Path:
    """configs/paper_tables.toml."""
    return REPO_DIR / "configs" / "paper_tables.toml"


@pytest.fixture(scope="session")
def paper_context(paper_config_path: Path):
    """What a controller of configs/paper_tables.toml is made from (`ControllerContext`)."""
    from hydftc.controllers import ControllerContext
    from hydftc.plant import compile_plant
    from hydftc.simulation import build_scenario
    from hydftc.simulation.config import load_config

    config = load_config(paper_config_path)
    scenario = build_scenario(config)
    return ControllerContext(scenario.robot, compile_plant(scenario.model), scenario.reference,
                             config["simulation"]["controller_period"], config["controller"])
