"""The generated kinematics kernel: bit-identical to the generic passes, equal to Pinocchio."""

import numpy as np
import pytest

from hydftc.actuators import actuator_arrays
from hydftc.errors import HydftcError
from hydftc.model.tree import scaled_masses
from hydftc.model.tree_dynamics import rigid_body_terms
from hydftc.plant import actuator_geometry, build_plant
from hydftc.plant.kinematics_kernel import (
    CACHE_ENV,
    evaluate_kinematics,
    kinematics_layout,
    kinematics_source,
    load_kernel,
)

RTOL = 1e-10  # against Pinocchio, relative to each block's largest entry
SAMPLES = 200  # random states per robot


def random_states(robot, rng, samples=SAMPLES):
    lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
    for _ in range(samples):
        yield rng.uniform(lo, hi), rng.uniform(-5.0, 5.0, robot.n)


def generic_kinematics(params, q, v):
    """The kernel's outputs from the generic numba tree passes (what it was traced from)."""
    n = q.shape[0]
    nf = params.tree.frame_joint.shape[0]
    mass, bias = np.zeros((n, n)), np.zeros(n)
    positions, jacobians = np.zeros((nf, 3)), np.zeros((nf, 3, n))
    length, jacobian = np.zeros(n), np.zeros((n, n))
    rigid_body_terms(params.tree, q, v, mass, bias, positions, jacobians)
    actuator_geometry(params.actuators.kind, params.base_frame, params.rod_frame, q, positions,
                      jacobians, length, jacobian)
    return np.concatenate([mass.ravel(), bias, length, jacobian.ravel(),
                           jacobians[params.end_effector_frame].ravel()])


def plant_of(robot, quiet_disturbances):
    return build_plant(robot, actuator_arrays(robot), quiet_disturbances(robot))


@pytest.mark.parametrize("name", ["leg", "planar3", "planar3_rotary"])
def test_kernel_is_bit_identical_to_the_generic_passes(name, request, quiet_disturbances):
    robot = request.getfixturevalue(name)
    params = plant_of(robot, quiet_disturbances)
    rng = np.random.default_rng(7)
    for q, v in random_states(robot, rng):
        expected = generic_kinematics(params, q, v)
        actual = evaluate_kinematics(params.kinematics, q, v)
        assert np.array_equal(actual, expected), np.max(np.abs(actual - expected))


def test_mass_scaled_plant_gets_its_own_bit_identical_kernel(leg, quiet_disturbances):
    params = plant_of(leg, quiet_disturbances)
    tree = scaled_masses(params.tree, np.array([1.3, 0.8]))
    act = params.actuators
    scaled = params._replace(tree=tree, kinematics=load_kernel(kinematics_source(
        tree, act.kind, params.base_frame, params.rod_frame, params.end_effector_frame)).address)
    assert scaled.kinematics != params.kinematics
    q, v = np.array([-0.3, 1.2]), np.array([2.0, -1.0])
    assert np.array_equal(evaluate_kinematics(scaled.kinematics, q, v),
                          generic_kinematics(scaled, q, v))
    assert not np.array_equal(evaluate_kinematics(scaled.kinematics, q, v),
                              evaluate_kinematics(params.kinematics, q, v))


@pytest.mark.parametrize("name", ["leg", "planar3", "planar3_rotary"])
def test_kernel_matches_pinocchio(name, request, quiet_disturbances):
    robot = request.getfixturevalue(name)
    params = plant_of(robot, quiet_disturbances)
    n = robot.n
    layout = kinematics_layout(n)
    rng = np.random.default_rng(11)
    for q, v in random_states(robot, rng, samples=50):
        out = evaluate_kinematics(params.kinematics, q, v)
        blocks = {
            "M": (out[layout.mass : layout.bias].reshape(n, n), robot.mass_matrix(q)),
            "Cv+G": (out[layout.bias : layout.length], robot.coriolis(q, v) + robot.gravity(q)),
            "c": (out[layout.length : layout.jacobian], robot.cylinder_lengths(q)),
            "J_a": (out[layout.jacobian : layout.end_effector_jacobian].reshape(n, n),
                    robot.actuator_jacobian(q)),
            "J_ee": (out[layout.end_effector_jacobian :].reshape(3, n),
                     robot.frame_jacobian(robot.end_effector, q)[:3]),
        }
        for what, (actual, reference) in blocks.items():
            scale = np.max(np.abs(reference))
            np.testing.assert_allclose(actual, reference, rtol=0, atol=RTOL * scale, err_msg=what)


def test_kernel_source_is_written_once_per_robot(leg, quiet_disturbances, tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    params = plant_of(leg, quiet_disturbances)
    files = sorted((tmp_path / "kernels").glob("kinematics_*.py"))
    assert len(files) == 1
    stamp = files[0].stat().st_mtime_ns
    plant_of(leg, quiet_disturbances)  # same robot: same file, not rewritten
    assert sorted((tmp_path / "kernels").glob("kinematics_*.py")) == files
    assert files[0].stat().st_mtime_ns == stamp
    assert "robot" in files[0].read_text() and params.kinematics is not None


def test_unwritable_cache_is_a_clear_error(leg, quiet_disturbances, tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv(CACHE_ENV, str(blocker))
    with pytest.raises(HydftcError, match=f"cannot write the generated kernel .*{CACHE_ENV}"):
        plant_of(leg, quiet_disturbances)


def test_layout_covers_the_output_without_overlap():
    for n in (1, 2, 5):
        layout = kinematics_layout(n)
        starts = list(layout[:-1]) + [layout.size]
        sizes = [n * n, n, n, n * n, 3 * n]
        assert [b - a for a, b in zip(starts, starts[1:])] == sizes
