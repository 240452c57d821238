"""Four-bar linkage: closed form vs finite differences, a numerical loop closure, Pinocchio."""

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from hydftc.core.errors import ModelError
from hydftc.model import Robot, load_robot
from hydftc.model.linkage import FourBar, four_bar_length, four_bar_pin

SEEDS = range(6)
FD_STEP = 1e-6  # central-difference step [rad]
FD_TOL = 1e-8  # absolute tolerance of the central difference of c [m/rad]
CLOSURE_TOL = 1e-10  # agreement of the closed form with the numerical closure [m]
AXIS = np.array([0.0, 1.0, 0.0])  # every joint axis of the planar3 robots (world +y)
# planar3_machine's four-bar: rocker 0.06 m, coupler 0.075 m, pin on the right branch
ROCKER, COUPLER = 0.06, 0.075
BAR = FourBar((0.07, 0.0), (0.27, 0.05), (0.0, 0.05), ROCKER, COUPLER, -1.0)


@pytest.fixture(scope="module")
def linkage_robot(test_robots_dir: Path) -> Robot:
    return load_robot(test_robots_dir / "planar3_machine.urdf")


def numerical_pin(a: np.ndarray, c: np.ndarray, branch: float) -> np.ndarray:
    """D (3,) [m] from |D - A| = rocker, |D - C| = coupler by a root search on the rocker angle.

    The rocker angle theta in the plane x-z (perpendicular to AXIS) is bracketed on a grid and
    refined with Brent's method; of the two closures the one on `branch`'s side of A -> C is kept.
    """

    def pin(theta: float) -> np.ndarray:
        return a + ROCKER * np.array([np.cos(theta), 0.0, np.sin(theta)])

    def residual(theta: float) -> float:
        return float(np.linalg.norm(pin(theta) - c) - COUPLER)

    grid = np.linspace(-np.pi, np.pi, 721)
    values = [residual(x) for x in grid]
    roots = [brentq(residual, grid[k], grid[k + 1], xtol=1e-15)
             for k in range(len(grid) - 1) if values[k] * values[k + 1] < 0.0]  # fmt: skip
    sides = [np.cross(c - a, pin(x) - a) @ AXIS * branch for x in roots]
    return pin(roots[int(np.argmax(sides))])


@pytest.mark.parametrize("seed", SEEDS)
def test_lever_arm_matches_finite_differences(seed: int) -> None:
    for q in np.random.default_rng(seed).uniform(-1.0, 1.0, 20):
        c_plus, _ = four_bar_length(q + FD_STEP, BAR.vector())
        c_minus, _ = four_bar_length(q - FD_STEP, BAR.vector())
        _, lever = four_bar_length(q, BAR.vector())
        assert lever == pytest.approx((c_plus - c_minus) / (2 * FD_STEP), abs=FD_TOL)


@pytest.mark.parametrize("seed", SEEDS)
def test_pin_velocity_matches_finite_differences(seed: int) -> None:
    q = np.random.default_rng(seed).uniform(-1.0, 1.0)
    plus, minus = four_bar_pin(q + FD_STEP, BAR.vector()), four_bar_pin(q - FD_STEP, BAR.vector())
    _, _, dx, dy, _ = four_bar_pin(q, BAR.vector())
    fd = (np.array(plus[:2]) - np.array(minus[:2])) / (2 * FD_STEP)
    np.testing.assert_allclose([dx, dy], fd, atol=FD_TOL)


@pytest.mark.parametrize("seed", SEEDS)
def test_closed_form_matches_numerical_loop_closure_on_pinocchio_frames(
    linkage_robot: Robot, seed: int
) -> None:
    """The pins placed by Pinocchio, the loop closed by scipy: same c as the robot's closed form."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(linkage_robot.q_min, linkage_robot.q_max)
    a = linkage_robot.frame_position("rocker_pivot", q)
    c = linkage_robot.frame_position("coupler_pin", q)
    e = linkage_robot.frame_position("cyl3_base", q)
    d = numerical_pin(a, c, branch=-1.0)
    assert np.linalg.norm(d - a) == pytest.approx(ROCKER, abs=CLOSURE_TOL)
    assert linkage_robot.valve_positions(q)[2] == pytest.approx(np.linalg.norm(d - e),
                                                                 abs=CLOSURE_TOL)  # fmt: skip


def test_robot_reads_the_four_bar_from_its_frames(linkage_robot: Robot) -> None:
    bar = linkage_robot.four_bars[2]
    np.testing.assert_allclose(bar.vector(), BAR.vector(), atol=1e-15)
    assert linkage_robot.four_bars[:2] == (None, None)


def _edited(tmp_path: Path, test_robots_dir: Path, *edits: tuple[str, str]) -> Path:
    text = (test_robots_dir / "planar3_machine.urdf").read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / "planar3_machine.urdf"
    path.write_text(text)
    return path


LINKAGE = 'rocker="0.06"\n                    coupler="0.075" branch="right"'
J3_LIMIT = '<limit lower="-1.0" upper="1.0" effort="500" velocity="10"/>\n    <dynamics damping="4"'


@pytest.mark.parametrize(
    ("edits", "message"),
    [
        # |A C| = sqrt(0.0074 - 0.007 sin 1) = 0.0388 m at q3 = -1, below rocker - coupler
        ([(LINKAGE, LINKAGE.replace("0.075", "0.01"))],
         r"planar3_machine.urdf: actuator 'cylinder3' on joint 'j3': the bars cannot close at "
         r"q = -1.0000 rad: ground-output distance \|A C\| = 0.03885 m, allowed between "
         r"\|rocker - coupler\| = 0.05 m and rocker \+ coupler = 0.07 m"),
        # |A C| peaks at 0.12 m at q3 = pi / 2: rocker + coupler just above, the bars align there
        ([(LINKAGE, LINKAGE.replace("0.075", "0.0600001")),
          (J3_LIMIT, J3_LIMIT.replace('upper="1.0"', 'upper="1.6"'))],
         r"actuator 'cylinder3' on joint 'j3': the linkage passes a dead point at q = 1\.\d{4} "
         r"rad: rocker and coupler aligned \(\|sin\| of their angle .*, allowed >= 0.087\) inside "
         r"the joint range"),
        ([(LINKAGE, LINKAGE.replace("right", "up"))],
         r"<hydftc:linkage> of actuator 'cylinder3': attribute 'branch' = 'up' must be one of "
         r"left, right"),
        ([('output="coupler_pin"', 'output="cyl3_base"')],
         r"<hydftc:linkage> of actuator 'cylinder3': attribute 'output' = 'cyl3_base' must be "
         r"three different frames"),
        ([('<origin xyz="0.05 0 0" rpy="0 0 0"/>\n  </joint>\n  <link name="coupler_pin"/>',
           '<origin xyz="0.05 0.002 0" rpy="0 0 0"/>\n  </joint>\n  <link name="coupler_pin"/>')],
         r"planar3_machine.urdf: <hydftc:linkage> of actuator 'cylinder3': attribute 'output' = "
         r"'coupler_pin' lies 2.000 mm off the linkage plane along the joint axis; allowed: "
         r"within 0.001 mm \(a planar four-bar\)"),
        ([('<parent link="link3"/>\n    <child link="coupler_pin"/>',
           '<parent link="link2"/>\n    <child link="coupler_pin"/>')],
         r"<hydftc:linkage> of actuator 'cylinder3': attribute 'output' = 'coupler_pin' moves "
         r"with joint j2; allowed: a frame on the child body of joint 'j3' \(j3\)"),
        ([('<joint name="j3" type="revolute">', '<joint name="j3" type="prismatic">')],
         r"actuator 'cylinder3' with a <hydftc:linkage> is on joint 'j3', of type 'prismatic'; "
         r"allowed: a revolute joint \(use <hydftc:pivots> for a prismatic one\)"),
        ([('<hydftc:linkage base="cyl3_base"',
           '<hydftc:pivots base="cyl2_base" rod="cyl2_rod"/>\n    '
           '<hydftc:linkage base="cyl3_base"')],
         r"<hydftc:actuator> 'cylinder3': a cylinder needs exactly one of <hydftc:pivots> \(pins "
         r"on the bodies\) or <hydftc:linkage> \(a four-bar\), found <hydftc:pivots> and "
         r"<hydftc:linkage>"),
    ],
    ids=["cannot-close", "dead-point", "branch", "same-frame", "off-plane", "wrong-body",
         "prismatic", "pivots-and-linkage"],
)
def test_bad_linkages_are_one_line_errors(tmp_path, test_robots_dir, edits, message) -> None:
    with pytest.raises(ModelError, match=message) as error:
        load_robot(_edited(tmp_path, test_robots_dir, *edits))
    assert "\n" not in str(error.value)
