"""Shared fixtures: the robots are loaded once per test session."""

from pathlib import Path

import pytest

from hydftc.model import Robot, load_robot

TESTS_DIR = Path(__file__).parent
REPO_DIR = TESTS_DIR.parent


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
