"""Robot: rigid-body dynamics and actuator kinematics vs closed forms and finite differences."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from notebook_arm import ARM_URDF

from hydftc.core.errors import ModelError
from hydftc.model import Robot, StateShapeError, load_robot

SEEDS = range(8)
G0 = 9.81  # Pinocchio's default gravity [m/s^2]
FD_STEP = 1e-6  # central-difference step [rad]
FD_TOL = 1e-8  # absolute tolerance of central differences of c [m/rad]
L0, L1, L2, L3 = 0.08, 0.35, 0.35, 0.02  # published leg lengths [m] (IIT Table IV)
DEG = np.pi / 180.0
TURNS = 3.0  # continuous joints are drawn in [-3 pi, 3 pi]: beyond +-pi, past a full turn


# --------------------------------------------------------------------------- helpers
def random_state(robot: Robot, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeded q within the joint limits (+-TURNS pi on a continuous joint), and v, a in [-3, 3]."""
    rng = np.random.default_rng(seed)
    turns = np.where(robot.continuous, TURNS, 1.0)  # (n,)
    q = rng.uniform(robot.range_min * turns, robot.range_max * turns)
    return q, rng.uniform(-3, 3, robot.n), rng.uniform(-3, 3, robot.n)


def link_params(urdf: Path) -> dict[str, tuple[float, np.ndarray, float]]:
    """Link name -> (mass [kg], COM in the link frame (3,) [m], I_com about y [kg m^2])."""
    out = {}
    for link in ET.parse(urdf).getroot().iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        com = np.array([float(x) for x in inertial.find("origin").get("xyz").split()])
        mass = float(inertial.find("mass").get("value"))
        out[link.get("name")] = (mass, com, float(inertial.find("inertia").get("iyy")))
    return out


def leg_closed_form(urdf: Path, q: np.ndarray, v: np.ndarray):
    """M, C v, G of the two-link leg from the URDF's masses, COMs and I_com (COM on link axis)."""
    p = link_params(urdf)
    m1, com1, i1 = p["upper_leg"]
    m2, com2, i2 = p["lower_leg"]
    d1, d2 = -com1[2], -com2[2]  # COM distances below the joints [m]
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    m22 = i2 + m2 * d2**2
    m12 = m22 + m2 * L1 * d2 * c2
    m11 = i1 + m1 * d1**2 + i2 + m2 * (L1**2 + d2**2 + 2 * L1 * d2 * c2)
    mass = np.array([[m11, m12], [m12, m22]])
    h = m2 * L1 * d2 * s2
    cv = np.array([-h * (2 * v[0] * v[1] + v[1] ** 2), h * v[0] ** 2])
    s1, s12 = np.sin(q[0]), np.sin(q[0] + q[1])
    grav = G0 * np.array([m1 * d1 * s1 + m2 * (L1 * s1 + d2 * s12), m2 * d2 * s12])
    return mass, cv, grav


def planar_mass_matrix(robot: Robot, q: np.ndarray) -> np.ndarray:
    """M of a chain of +y revolute joints from link masses, COMs and Iyy (no Pinocchio dynamics).

    Joint origins are taken from the model's placements (pure translations); COM Jacobian
    columns are e_y x (p_com - o_j) = ((p - o)_z, 0, -(p - o)_x).
    """
    params = link_params(robot.path)
    model = robot.model
    rot, pos, origins = np.eye(3), np.zeros(3), []
    mass = np.zeros((robot.n, robot.n))
    for j in range(1, model.njoints):
        pos = pos + rot @ model.jointPlacements[j].translation
        rot = rot @ pin.exp3(np.array([0.0, q[j - 1], 0.0]))
        origins.append(pos)
        m, com, iyy = params[_child(robot, j)]
        p_com = pos + rot @ com
        jac = np.zeros((3, robot.n))
        for k, o in enumerate(origins):
            r = p_com - o
            jac[:, k] = (r[2], 0.0, -r[0])
        w = np.zeros(robot.n)
        w[: len(origins)] = 1.0
        mass += m * jac.T @ jac + iyy * np.outer(w, w)
    return mass


def _child(robot: Robot, joint_id: int) -> str:
    """Name of the link a joint moves (the first BODY frame whose parent joint is it)."""
    for frame in robot.model.frames:
        if frame.parentJoint == joint_id and frame.type == pin.FrameType.BODY:
            return frame.name
    raise LookupError(joint_id)


def fd_lengths(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Central finite differences of valve_positions (n_v, n) [m/rad]."""
    jac = np.empty((len(robot.valve_actuators), robot.n))
    for k in range(robot.n):
        dq = np.zeros(robot.n)
        dq[k] = FD_STEP
        jac[:, k] = (robot.valve_positions(q + dq) - robot.valve_positions(q - dq)) / (
            2 * FD_STEP
        )
    return jac


def fd_mass_derivatives(robot: Robot, q: np.ndarray, v: np.ndarray):
    """dM/dt = sum_k dM/dq_k v_k (n, n) and grad_q (v^T M v) (n,) by central differences."""
    mdot = np.zeros((robot.n, robot.n))
    grad = np.zeros(robot.n)
    for k in range(robot.n):
        dq = np.zeros(robot.n)
        dq[k] = FD_STEP
        dm = (robot.mass_matrix(q + dq) - robot.mass_matrix(q - dq)) / (2 * FD_STEP)
        mdot += dm * v[k]
        grad[k] = v @ dm @ v
    return mdot, grad


def triangle(a: float, b: float, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Published triangle model: length c [m] and lever arm dc/dgamma [m]."""
    c = np.sqrt(a**2 + b**2 - 2 * a * b * np.cos(gamma))
    return c, a * b * np.sin(gamma) / c


def leg_triangle(q1: np.ndarray, q2: np.ndarray):
    """(c1, dc1/dq1, c2, dc2/dq2) of the published HyQ model (Semini 2010, Table 6.1)."""
    c1, l1 = triangle(0.3219, 0.045, np.pi / 2 + q1 + 6.24 * DEG)
    c2, l2 = triangle(0.3218, 0.045, np.pi - q2 - (8.04 + 6.0) * DEG)
    return c1, l1, c2, -l2


# --------------------------------------------------------------------------- the leg
def test_leg_basic_attributes(leg: Robot) -> None:
    assert leg.n == 2 and leg.name == "hyq_leg"
    assert leg.joint_names == ("hip_fe", "knee_fe")
    assert leg.end_effector == "foot"
    assert [a.name for a in leg.valve_actuators] == ["hip_cylinder", "knee_cylinder"]
    np.testing.assert_allclose(leg.q_min, np.array([-70, 20]) * DEG, rtol=1e-14)
    np.testing.assert_allclose(leg.q_max, np.array([50, 140]) * DEG, rtol=1e-14)
    np.testing.assert_array_equal(leg.joint_damping, [10.0, 10.0])
    np.testing.assert_array_equal(leg.joint_coulomb, [1.0, 1.0])
    assert isinstance(leg.model, pin.Model)
    with pytest.raises(ValueError):
        leg.q_min[0] = 0.0  # read-only


def test_leg_inertias_are_table1_about_the_com(leg: Robot) -> None:
    """The default leg reads Table 1's J_c as centroidal inertias, COM at mid-link."""
    for joint, (mass, i_com) in zip((1, 2), ((1.77, 0.0704), (1.48, 0.0486)), strict=True):
        inertia = leg.model.inertias[joint]
        assert inertia.mass == pytest.approx(mass, rel=1e-14)
        assert np.linalg.norm(inertia.lever) == pytest.approx(0.175, rel=1e-12)
        assert inertia.inertia[1, 1] == pytest.approx(i_com, rel=1e-12)


def test_joint_inertia_variant_matches_table1_about_the_joints(robots_dir: Path) -> None:
    """The variant reads them about the joint axes: I_com + m d^2 = J."""
    variant = load_robot(robots_dir / "hyq_leg_joint_inertia.urdf")
    for joint, (mass, i_joint) in zip((1, 2), ((1.77, 0.0704), (1.48, 0.0486)), strict=True):
        inertia = variant.model.inertias[joint]
        d = np.linalg.norm(inertia.lever)
        assert inertia.inertia[1, 1] + mass * d**2 == pytest.approx(i_joint, rel=1e-12)


@pytest.mark.parametrize("seed", SEEDS)
def test_leg_dynamics_match_closed_form(leg: Robot, seed: int) -> None:
    q, v, _ = random_state(leg, seed)
    mass, cv, grav = leg_closed_form(leg.path, q, v)
    np.testing.assert_allclose(leg.mass_matrix(q), mass, rtol=1e-10, atol=0)
    np.testing.assert_allclose(leg.coriolis(q, v), cv, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(leg.gravity(q), grav, rtol=1e-10, atol=0)


@pytest.mark.parametrize("seed", SEEDS)
def test_leg_foot_position_matches_published_formula(leg: Robot, seed: int) -> None:
    """The formula's -l3 is the foot sphere's radius: contact point = foot centre - l3 e_z."""
    q, _, _ = random_state(leg, seed)
    x = -L1 * np.sin(q[0]) - L2 * np.sin(q[0] + q[1])
    z = -L0 - L1 * np.cos(q[0]) - L2 * np.cos(q[0] + q[1]) - L3
    contact = leg.frame_position("foot", q) - np.array([0.0, 0.0, L3])
    np.testing.assert_allclose(contact, [x, 0.0, z], atol=1e-14)


def test_leg_cylinders_match_triangle_model(leg: Robot) -> None:
    """c(q) and dc/dq reproduce the published triangle model over the whole joint ranges."""
    q1 = np.linspace(leg.q_min[0], leg.q_max[0], 241)
    q2 = np.linspace(leg.q_min[1], leg.q_max[1], 241)
    c1, l1, c2, l2 = leg_triangle(q1, q2)
    qs = np.stack([q1, q2], axis=1)
    c = np.array([leg.valve_positions(q) for q in qs])  # (N, 2)
    ja = np.array([np.diag(leg.valve_jacobian(q)) for q in qs])  # (N, 2)
    err_c = np.abs(c - np.stack([c1, c2], axis=1)).max()
    err_l = np.abs(ja - np.stack([l1, l2], axis=1)).max()
    print(f"max |c - c_triangle| = {1e3 * err_c:.3e} mm, max |J_a - L| = {1e3 * err_l:.3e} mm")
    assert err_c < 1e-9  # spec: 0.5 mm; pivots are exact to 1e-10 m
    assert err_l < 1e-9
    assert np.all(ja[:, 0] > 0) and np.all(ja[:, 1] < 0)  # dc/dq1 = +L1, dc/dq2 = -L2


def test_leg_strokes_span_published_ranges(leg: Robot) -> None:
    q1 = np.linspace(leg.q_min[0], leg.q_max[0], 1201)
    q2 = np.linspace(leg.q_min[1], leg.q_max[1], 1201)
    c = np.array([leg.valve_positions(q) for q in np.stack([q1, q2], axis=1)])  # (N, 2)
    assert 1e3 * c[0, 0] == pytest.approx(282.2, abs=0.05)
    assert 1e3 * c[-1, 0] == pytest.approx(360.2, abs=0.05)
    assert 1e3 * c[0, 1] == pytest.approx(360.0, abs=0.05)
    assert 1e3 * c[-1, 1] == pytest.approx(282.0, abs=0.05)
    for spec, col in zip(leg.valve_actuators, c.T, strict=True):
        assert (
            spec.retracted_length <= col.min() and col.max() <= spec.retracted_length + spec.stroke
        )


@pytest.mark.parametrize("seed", SEEDS)
def test_leg_frame_jacobian_against_fd(leg: Robot, seed: int) -> None:
    q, _, _ = random_state(leg, seed)
    jac = leg.frame_jacobian("foot", q)
    assert jac.shape == (6, 2)
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = FD_STEP
        fd = (leg.frame_position("foot", q + dq) - leg.frame_position("foot", q - dq)) / (
            2 * FD_STEP
        )
        np.testing.assert_allclose(jac[:3, k], fd, atol=1e-8)
    np.testing.assert_allclose(jac[3:], [[0, 0], [1, 1], [0, 0]], atol=1e-15)


# --------------------------------------------------------------------------- every robot
ROBOTS = ["leg", "planar3", "planar3_rotary", "planar3_across", "planar3_machine",
          "planar3_continuous", "planar3_twin", "planar3_each"]


@pytest.fixture(params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> Robot:
    return request.getfixturevalue(request.param)


@pytest.mark.parametrize("seed", SEEDS)
def test_actuator_jacobian_against_fd(robot: Robot, seed: int) -> None:
    q, _, _ = random_state(robot, seed)
    q = np.clip(q, robot.q_min + 2 * FD_STEP, robot.q_max - 2 * FD_STEP)
    np.testing.assert_allclose(robot.valve_jacobian(q), fd_lengths(robot, q), atol=FD_TOL)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", ["planar3_twin", "excavator"])
def test_all_actuator_jacobian_against_fd(request: pytest.FixtureRequest, name: str,
                                          seed: int) -> None:
    """Each cylinder's row of J_a (n_a, n), twin cylinders of a valve group included."""
    robot = request.getfixturevalue(name)
    q, _, _ = random_state(robot, seed)
    q = np.clip(q, robot.q_min + 2 * FD_STEP, robot.q_max - 2 * FD_STEP)
    fd = np.column_stack([
        (robot.all_actuator_positions(q + FD_STEP * e)
         - robot.all_actuator_positions(q - FD_STEP * e)) / (2 * FD_STEP) for e in np.eye(robot.n)
    ])  # (n_a, n) [m/rad]
    np.testing.assert_allclose(robot.all_actuator_jacobian(q), fd, atol=FD_TOL)


@pytest.mark.parametrize("seed", SEEDS)
def test_excavator_jacobians_against_fd(excavator: Robot, seed: int) -> None:
    """The excavator's J_a (motor, two cylinders, a four-bar) and its bucket tip's Jacobian."""
    robot = excavator
    q, _, _ = random_state(robot, seed)
    q = np.clip(q, robot.q_min + 2 * FD_STEP, robot.q_max - 2 * FD_STEP)
    np.testing.assert_allclose(robot.valve_jacobian(q), fd_lengths(robot, q), atol=FD_TOL)
    tip = np.column_stack([
        (robot.frame_position("bucket_tip", q + FD_STEP * e)
         - robot.frame_position("bucket_tip", q - FD_STEP * e)) / (2 * FD_STEP)
        for e in np.eye(robot.n)
    ])  # (3, n) [m/rad]
    np.testing.assert_allclose(robot.frame_jacobian("bucket_tip", q)[:3], tip, atol=1e-7)


@pytest.mark.parametrize("seed", SEEDS)
def test_mass_matrix_symmetric_positive_definite(robot: Robot, seed: int) -> None:
    q, _, _ = random_state(robot, seed)
    mass = robot.mass_matrix(q)
    np.testing.assert_array_equal(mass, mass.T)
    assert np.linalg.eigvalsh(mass).min() > 0


@pytest.mark.parametrize("seed", SEEDS)
def test_mass_matrix_matches_planar_closed_form(robot: Robot, seed: int) -> None:
    q, _, _ = random_state(robot, seed)
    np.testing.assert_allclose(robot.mass_matrix(q), planar_mass_matrix(robot, q), rtol=1e-10)


@pytest.mark.parametrize("seed", SEEDS)
def test_coriolis_consistent_with_mass_matrix(robot: Robot, seed: int) -> None:
    """Lagrange: C(q, v) v = dM/dt v - 1/2 grad_q(v^T M v); hence v^T (dM/dt - 2 C) v = 0."""
    q, v, _ = random_state(robot, seed)
    q = np.clip(q, robot.q_min + 2 * FD_STEP, robot.q_max - 2 * FD_STEP)
    mdot, grad = fd_mass_derivatives(robot, q, v)
    cv = robot.coriolis(q, v)
    scale = np.abs(mdot @ v).max()
    np.testing.assert_allclose(cv, mdot @ v - 0.5 * grad, atol=1e-7 * scale)
    assert abs(v @ mdot @ v - 2 * v @ cv) < 1e-7 * scale * np.abs(v).max()


@pytest.mark.parametrize("seed", SEEDS)
def test_inverse_dynamics_decomposition(robot: Robot, seed: int) -> None:
    """M a + C v + G equals Pinocchio's full RNEA (ties the three terms together)."""
    q, v, a = random_state(robot, seed)
    total = robot.mass_matrix(q) @ a + robot.coriolis(q, v) + robot.gravity(q)
    data = robot.model.createData()
    np.testing.assert_allclose(total, pin.rnea(robot.model, data, robot.configuration(q), v, a),
                               rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("seed", SEEDS)
def test_gravity_matches_potential_energy_gradient(robot: Robot, seed: int) -> None:
    q, _, _ = random_state(robot, seed)
    q = np.clip(q, robot.q_min + 2 * FD_STEP, robot.q_max - 2 * FD_STEP)
    data = robot.model.createData()

    def potential(x: np.ndarray) -> float:
        return pin.computePotentialEnergy(robot.model, data, robot.configuration(x))

    grad = np.array(
        [(potential(q + FD_STEP * e) - potential(q - FD_STEP * e)) / (2 * FD_STEP)
         for e in np.eye(robot.n)]
    )  # fmt: skip
    np.testing.assert_allclose(robot.gravity(q), grad, atol=1e-7)


def test_actuators_ordered_and_cover_joints(robot: Robot) -> None:
    """Valves in joint order, every joint driven (several valves on one with a valve each)."""
    joints = [a.joint_index for a in robot.valve_actuators]
    assert joints == sorted(joints) and sorted(set(joints)) == list(range(robot.n))
    assert tuple(robot.joint_names[j] for j in joints) == tuple(
        a.joint for a in robot.valve_actuators)


def test_rotary_actuator_is_joint_angle_about_mid_range(planar3_rotary: Robot) -> None:
    q = np.array([0.3, 1.1, 0.7])
    mid = 0.5 * (planar3_rotary.q_min[2] + planar3_rotary.q_max[2])
    assert planar3_rotary.valve_positions(q)[2] == pytest.approx(q[2] - mid, abs=1e-15)
    jac = planar3_rotary.valve_jacobian(q)
    np.testing.assert_array_equal(jac[2], [0.0, 0.0, 1.0])


@pytest.mark.parametrize("name", ["robots/hyq_leg.urdf", "tests/robots/planar3.urdf",
                                  "tests/robots/planar3_rotary.urdf",
                                  "tests/robots/planar3_across.urdf",
                                  "tests/robots/planar3_machine.urdf"])  # fmt: skip
def test_annotated_files_are_plain_urdf(name: str) -> None:
    """urdfdom / Pinocchio and yourdfpy both accept (and ignore) the hydftc annotation."""
    path = Path(__file__).parents[1] / name
    model = pin.buildModelFromUrdf(str(path))
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)
    assert tuple(urdf.actuated_joint_names) == tuple(model.names[1:])


# --------------------------------------------------------------------------- input checks
@pytest.mark.parametrize(
    "call",
    [
        lambda r: r.mass_matrix(np.zeros(3)),
        lambda r: r.coriolis(np.zeros(2), np.zeros((2, 1))),
        lambda r: r.gravity([0.0]),
        lambda r: r.valve_positions(np.zeros((1, 2))),
        lambda r: r.valve_jacobian(np.zeros(4)),
        lambda r: r.frame_position("foot", np.zeros(1)),
    ],
)
def test_wrong_shapes_are_rejected(leg: Robot, call) -> None:
    with pytest.raises(StateShapeError, match=r"must have shape \(2,\), got"):
        call(leg)


def test_non_finite_state_rejected(leg: Robot) -> None:
    with pytest.raises(StateShapeError, match="v must be finite"):
        leg.coriolis(np.zeros(2), np.array([np.nan, 0.0]))


def test_unknown_frame_rejected(leg: Robot) -> None:
    with pytest.raises(ModelError, match="unknown frame 'toe'.*foot"):
        leg.frame_jacobian("toe", np.zeros(2))


def edited_copy(tmp_path: Path, source: Path, edits: dict[str, str]) -> Path:
    """A copy of the URDF `source` in tmp_path with each key replaced by its value (once)."""
    text = source.read_text()
    for old, new in edits.items():
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / source.name
    path.write_text(text)
    return path


@pytest.mark.parametrize(("name", "joint", "message"), [
    ("planar3_rotary", "j3", r"actuator 'rotary3' of type rotary is on joint 'j3'"),
    ("planar3_machine", "j1", r"actuator 'motor1' of type motor is on joint 'j1'"),
])  # fmt: skip
def test_rotating_actuators_need_a_revolute_joint(
    tmp_path: Path, test_robots_dir: Path, name: str, joint: str, message: str
) -> None:
    old = f'<joint name="{joint}" type="revolute">'
    path = edited_copy(tmp_path, test_robots_dir / f"{name}.urdf",
                       {old: old.replace("revolute", "prismatic")})  # fmt: skip
    with pytest.raises(ModelError, match=rf"{name}.urdf: {message}, of type 'prismatic'; "
                       r"allowed: a revolute joint \(use type=\"cylinder\" for a prismatic one\)"):
        load_robot(path)


def test_motor_is_joint_angle_with_constant_volumes(planar3_machine: Robot) -> None:
    motor = planar3_machine.valve_actuators[0]
    q = np.array([0.3, 1.1, 0.2])
    assert (motor.kind, motor.area_cap, motor.area_rod) == ("motor", 2.5e-5, 2.5e-5)
    assert planar3_machine.valve_positions(q)[0] == q[0]  # mid-range 0
    np.testing.assert_array_equal(planar3_machine.valve_jacobian(q)[0], [1.0, 0.0, 0.0])
    assert motor.chamber_volumes(-1.0) == motor.chamber_volumes(1.0) == (2e-5, 2e-5)


# --------------------------------------------------------------------------- continuous joints
def test_continuous_joint_is_an_unbounded_angle(planar3_continuous: Robot) -> None:
    """q holds the angle itself; Pinocchio gets (cos, sin), as its own integrate gives them."""
    robot = planar3_continuous
    assert robot.n == 3 and robot.model.nq == 4
    np.testing.assert_array_equal(robot.continuous, [True, False, False])
    assert (robot.q_min[0], robot.q_max[0]) == (-np.inf, np.inf)
    assert (robot.range_min[0], robot.range_max[0]) == (-np.pi, np.pi)
    neutral = pin.neutral(robot.model)  # (nq,)
    np.testing.assert_array_equal(robot.configuration(np.zeros(3))[:2], neutral[:2])
    q = np.array([7.5, 1.1, 0.2])  # [rad], beyond 2 pi on j1
    ref = pin.integrate(robot.model, neutral, q)  # (nq,)
    np.testing.assert_allclose(robot.configuration(q), ref, rtol=0, atol=1e-14)
    assert robot.valve_positions(q)[0] == 7.5  # the motor's c is the angle (mid-range 0)
    turned = q - np.array([4 * np.pi, 0.0, 0.0])
    for what in ("mass_matrix", "gravity", "valve_jacobian"):
        np.testing.assert_allclose(getattr(robot, what)(q), getattr(robot, what)(turned),
                                   rtol=1e-12, atol=1e-9, err_msg=what)
    np.testing.assert_allclose(robot.frame_position("tool", q),
                               robot.frame_position("tool", turned), atol=1e-12)


_CONTINUOUS_J1 = {'<joint name="j1" type="revolute">': '<joint name="j1" type="continuous">'}
_CONTINUOUS_J3 = {'<joint name="j3" type="revolute">': '<joint name="j3" type="continuous">'}


@pytest.mark.parametrize(("name", "edits", "message"), [
    ("planar3_rotary", _CONTINUOUS_J3,
     r"<hydftc:actuator> 'rotary3': attribute 'type' = 'rotary' must be 'motor' on continuous "
     r"joint 'j3' \(a rotary vane actuator has a limited range: make the joint revolute"),
    ("planar3_machine", _CONTINUOUS_J3,
     r"<hydftc:actuator> 'cylinder3': attribute 'type' = 'cylinder' must be 'motor' on continuous "
     r"joint 'j3' \(a cylinder through a <hydftc:linkage> has a limited range"),
    ("planar3_machine", {**_CONTINUOUS_J1, '<hydftc:motor ': '<hydftc:end_stop stiffness="1e5" '
                         'damping="0"/><hydftc:motor '},
     r"<hydftc:end_stop> of actuator 'motor1': <hydftc:end_stop> on continuous joint 'j1'; "
     r"allowed: none \(a continuous joint has no range ends\)"),
    ("planar3_machine", {**_CONTINUOUS_J1, '<parent link="link1"/>\n    <child link="cyl2_base"/>':
                         '<parent link="base"/>\n    <child link="cyl2_base"/>'},
     r"<hydftc:pivots> of actuator 'cylinder2': the chain between frames 'cyl2_base' and "
     r"'cyl2_rod' crosses continuous joint 'j1'; allowed: joints with limits"),
])  # fmt: skip
def test_continuous_joint_takes_a_motor_only(
    tmp_path: Path, test_robots_dir: Path, name: str, edits: dict[str, str], message: str
) -> None:
    path = edited_copy(tmp_path, test_robots_dir / f"{name}.urdf", edits)
    with pytest.raises(ModelError, match=rf"^{name}.urdf: {message}"):
        load_robot(path)


def test_one_joint_robot_loads(tmp_path: Path) -> None:
    """n = 1: Pinocchio gives 1-D Jacobians (the range check once failed on them)."""
    path = tmp_path / "arm1.urdf"
    path.write_text(ARM_URDF)
    arm = load_robot(path)
    assert arm.n == 1 and arm.mass_matrix([0.0])[0, 0] == pytest.approx(0.0417 + 2 * 0.25**2)


def test_loading_again_gives_an_independent_robot(tmp_path: Path) -> None:
    """A second load of one file skips the checks but shares nothing writable with the first."""
    path = tmp_path / "arm1.urdf"
    path.write_text(ARM_URDF)
    first, second = load_robot(path), load_robot(path)
    assert first is not second and first.model is not second.model
    second.model.gravity.linear[:] = 0.0
    assert first.gravity([0.3])[0] != 0.0 and second.gravity([0.3])[0] == 0.0
    assert first.mass_matrix([0.3])[0, 0] == second.mass_matrix([0.3])[0, 0]


def test_an_edited_file_is_loaded_and_checked_anew(tmp_path: Path) -> None:
    """The cache is keyed on the file's content: an edit is seen, a bad edit fails each time."""
    path = tmp_path / "arm1.urdf"
    path.write_text(ARM_URDF)
    light = load_robot(path).mass_matrix([0.0])[0, 0]
    path.write_text(ARM_URDF.replace('<mass value="2.0"/>', '<mass value="3.0"/>'))
    assert load_robot(path).mass_matrix([0.0])[0, 0] == pytest.approx(light + 0.25**2)
    path.write_text(ARM_URDF.replace('stroke="0.160"', 'stroke="0.010"'))
    for _ in range(2):
        with pytest.raises(ModelError, match="beyond retracted_length"):
            load_robot(path)


# --------------------------------------------------------------------------- across joints
def _across_length(q: np.ndarray) -> float:
    """Cylinder 3 of planar3_across in the plane of link1 (x, z): pins from its URDF [m]."""

    def rotate(angle: float, p: tuple[float, float]) -> np.ndarray:  # about +y, (x, z)
        c, s = np.cos(angle), np.sin(angle)
        return np.array([c * p[0] + s * p[1], -s * p[0] + c * p[1]])

    j3 = np.array([0.0, -0.4]) + rotate(q[1], (0.0, -0.3))
    return float(np.linalg.norm(j3 + rotate(q[1] + q[2], (0.05, 0.02)) - (0.06, -0.25)))


@pytest.mark.parametrize("seed", SEEDS)
def test_cylinder_across_two_joints(planar3_across: Robot, seed: int) -> None:
    """c3 is the planar closed form of q2 and q3; its J_a row has two non-zeros."""
    q, _, _ = random_state(planar3_across, seed)
    assert planar3_across.valve_positions(q)[2] == pytest.approx(_across_length(q), abs=1e-12)
    row = planar3_across.valve_jacobian(q)[2]
    assert row[0] == pytest.approx(0.0, abs=1e-15) and abs(row[1]) > 1e-3 and row[2] > 7e-3


def test_cylinder_pins_must_span_its_joint(tmp_path: Path, test_robots_dir: Path) -> None:
    """Pins on link1 and link2 span j2 only: they cannot drive j3."""
    old = '<parent link="link3"/>\n    <child link="cyl3_rod"/>'
    path = edited_copy(tmp_path, test_robots_dir / "planar3_across.urdf",
                       {old: old.replace("link3", "link2")})  # fmt: skip
    with pytest.raises(ModelError, match=r"planar3_across.urdf: <hydftc:pivots> of actuator "
                       r"'cylinder3': frames 'cyl3_base', 'cyl3_rod' move with joints j1, j2; "
                       r"joint 'j3' must lie on the chain between them \(joints there: j2\)"):
        load_robot(path)


#: Edits of planar3_across.urdf after which cylinders 2 and 3 both span j2-j3 and their rows of
#: J_a become parallel inside the ranges.
SINGULAR_ACROSS_EDITS = {
    'xyz="-0.0249583542 0.03 -0.1512489587"': 'xyz="-0.0755 0 -0.3576"',  # on link1
    '<parent link="link2"/>\n    <child link="cyl2_rod"/>':
        '<parent link="link3"/>\n    <child link="cyl2_rod"/>',
    'xyz="-0.0226443143 0.03 -0.0445784144"': 'xyz="0.0273 0 0.0147"',
    'stroke="0.085" retracted_length="0.21"\n                     volume_cap="1.6e-5" '
    'volume_rod="1.1e-5"': 'stroke="0.185" retracted_length="0.18"\n                     '
    'volume_cap="3.5e-5" volume_rod="2.5e-5"',
}


def test_singular_actuator_jacobian_is_rejected_with_its_pose(
    tmp_path: Path, test_robots_dir: Path
) -> None:
    """Cylinders 2 and 3 both span j2-j3; their rows of J_a become parallel inside the ranges.

    Each one alone is valid (stroke, volumes, one-signed lever on its own joint): only the
    J_a^T check finds the pose.
    """
    path = edited_copy(tmp_path, test_robots_dir / "planar3_across.urdf", SINGULAR_ACROSS_EDITS)
    with pytest.raises(ModelError, match=r"planar3_across.urdf: the actuator Jacobian J_a loses "
                       r"full column rank at q\[j1, j2, j3\] = \(-?\d\.\d{4}, \d\.\d{4}, "
                       r"-?\d\.\d{4}\) rad: inverse condition number .* of its row-normalised "
                       r"form, allowed >= 0.001 over the joint ranges; "
                       r"move the pins of cylinder2, cylinder3"):
        load_robot(path)


def test_a_singular_pose_between_coarse_grid_points_is_found(
    tmp_path: Path, test_robots_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """3 points per joint see an rcond of 0.05 at best; the local search finds the rank loss."""
    import hydftc.model.robot as robot_module

    path = edited_copy(tmp_path, test_robots_dir / "planar3_across.urdf", SINGULAR_ACROSS_EDITS)
    monkeypatch.setattr(robot_module, "JACOBIAN_GRID_POSES", 27)
    monkeypatch.setattr(robot_module, "MIN_JACOBIAN_RCOND", 0.0)  # load it to look at the grid
    robot = robot_module.Robot(path)
    grid = robot._grid((0, 1, 2), 27)
    rcond = robot_module.row_normalised_rcond(
        np.array([robot.all_actuator_jacobian(q) for q in grid]))
    assert rcond.min() > 0.05  # what the coarse grid alone sees
    monkeypatch.setattr(robot_module, "MIN_JACOBIAN_RCOND", 1e-3)
    with pytest.raises(ModelError, match=r"J_a loses full column rank at .* inverse condition "
                                         r"number (\d\.\d+e-0[4-9]|\d\.\d+e-[1-9]\d|0) "):
        robot_module.Robot(path)


def test_chain6_loads_with_strokes_inside_over_its_range(test_robots_dir: Path) -> None:
    """The 6-DOF scaling robot of the benchmark (docs/assumptions.md A57)."""
    robot = load_robot(test_robots_dir / "chain6.urdf")
    assert robot.n == 6 and len(robot.valve_actuators) == 6
    lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
    rng = np.random.default_rng(6)
    for q in lo + rng.random((20, 6)) * (hi - lo):
        lengths = robot.valve_positions(q)
        for spec, c in zip(robot.valve_actuators, lengths, strict=True):
            assert spec.retracted_length <= c <= spec.retracted_length + spec.stroke
        assert np.all(np.linalg.eigvalsh(robot.mass_matrix(q)) > 0.0)


def test_joint_positions_and_frame_id(robots_dir):
    robot = load_robot(robots_dir / "excavator.urdf")
    q = np.array([2.5, 0.3, -1.5, -0.6])  # [rad]
    np.testing.assert_allclose(robot.joint_positions(robot.configuration(q)), q, rtol=0,
                               atol=1e-15)
    assert robot.model.frames[robot.frame_id("bucket_tip")].name == "bucket_tip"
    with pytest.raises(ModelError, match="unknown frame 'bucket_lip'"):
        robot.frame_id("bucket_lip")
