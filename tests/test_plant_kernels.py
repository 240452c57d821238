"""The generated kernels: bit-identical to the generic kernels they are traced from, and to
Pinocchio within 1e-10; generated once per robot; shared across parameter values."""

import numba as nb
import numpy as np
import pytest
from test_plant_dynamics import disturbed, random_state

from hydftc.actuators import actuator_arrays
from hydftc.compiler.cfuncs import CACHE_ENV
from hydftc.core.errors import CompiledCodeError, HydftcError
from hydftc.model.tree import scaled_masses
from hydftc.model.tree_dynamics import make_rigid_body_workspace, rigid_body_terms_ws
from hydftc.plant import (
    actuator_geometry,
    build_plant,
    compile_plant,
    make_workspace,
    plant_derivative,
)
from hydftc.plant.dynamics import derivative_from_kinematics, update_time_terms
from hydftc.plant.geometry import valve_geometry
from hydftc.plant.kernels import evaluate_kinematics, parameter_vector
from hydftc.plant.parameters import (
    PlantDescription,
    PlantParams,
    joint_count,
    kinematics_layout,
)
from hydftc.simulation.setup import quiet as quiet_layout

RTOL = 1e-10  # against Pinocchio, relative to each block's largest entry
SAMPLES = 200  # random states per robot
ROBOTS = ["leg", "planar3", "planar3_rotary", "planar3_across", "planar3_machine",
          "planar3_continuous", "planar3_twin", "planar3_each"]
TURNS = 3.0  # a continuous joint's angle is drawn in [-3 pi, 3 pi]


def random_positions(robot, rng):
    """q (n,) within the joint limits, beyond +-pi on a continuous joint [rad]."""
    turns = np.where(robot.continuous, TURNS, 1.0)  # (n,)
    return rng.uniform(robot.range_min * turns, robot.range_max * turns)


@nb.njit
def generic_kinematics(params, rb, positions, jacobians, q, v, work):
    """What the kinematics kernel was traced from, compiled by numba as the plant used to run."""
    rigid_body_terms_ws(params.tree, rb, q, v, work.mass, work.bias, positions, jacobians)
    cyl = params.cylinders
    actuator_geometry(cyl.kind, cyl.joint, params.base_frame, params.rod_frame, cyl.linkage, q,
                      positions, jacobians, work.cylinder_length, work.cylinder_jacobian)
    valve_geometry(params.valve_of, params.valve_weight, work.cylinder_length,
                   work.cylinder_jacobian, work.length, work.jacobian)
    for k in range(3):
        for j in range(q.shape[0]):
            work.end_effector_jacobian[k, j] = jacobians[params.end_effector_frame, k, j]
    for c in range(params.contacts.frame.shape[0]):  # the contact frames (none: nothing)
        for k in range(3):
            work.contact_position[c, k] = positions[params.contacts.frame[c], k]
            for j in range(q.shape[0]):
                work.contact_jacobian[c, k, j] = jacobians[params.contacts.frame[c], k, j]


@nb.njit
def generic_derivative(params, rb, positions, jacobians, work, t, x, u, out):
    """What the derivative kernel was traced from."""
    n = work.bias.shape[0]  # joints
    generic_kinematics(params, rb, positions, jacobians, x[:n], x[n : 2 * n], work)
    update_time_terms(params, work, t)
    derivative_from_kinematics(params, work, x, u, out)


def generic_scratch(params):
    n, nf = joint_count(params), params.tree.frame_joint.shape[0]
    return (make_rigid_body_workspace(params.tree), np.zeros((nf, 3)), np.zeros((nf, 3, n)),
            make_workspace(params))


def quiet_description(robot, quiet_disturbances):
    return build_plant(robot, actuator_arrays(robot), quiet_disturbances(robot))


def quiet_plant(robot, quiet_disturbances):
    return compile_plant(quiet_description(robot, quiet_disturbances))


@pytest.mark.parametrize("name", ROBOTS)
def test_kinematics_kernel_is_bit_identical_to_the_generic_passes(
    name, request, quiet_disturbances
):
    robot = request.getfixturevalue(name)
    description = quiet_description(robot, quiet_disturbances)
    params = compile_plant(description)
    rb, positions, jacobians, work = generic_scratch(description)
    rng = np.random.default_rng(7)
    for _ in range(SAMPLES):
        q, v = random_positions(robot, rng), rng.uniform(-5.0, 5.0, robot.n)
        generic_kinematics(description, rb, positions, jacobians, q, v, work)
        actual = evaluate_kinematics(params, q, v)
        assert np.array_equal(actual, work.kinematics), np.max(np.abs(actual - work.kinematics))


@pytest.mark.parametrize("name", ROBOTS)
def test_derivative_kernel_is_bit_identical_to_the_generic_derivative(
    name, request, quiet_disturbances, faults_table
):
    """Every plant fault channel active: the traced arithmetic of each is the generic one."""
    robot = request.getfixturevalue(name)
    dist = disturbed(robot, quiet_disturbances, faults_table)
    description = build_plant(robot, actuator_arrays(robot), dist)
    params = compile_plant(description)
    rb, positions, jacobians, generic_work = generic_scratch(description)
    work = make_workspace(params)
    rng = np.random.default_rng(5)
    size = 2 * robot.n + 2 * len(robot.valve_actuators)  # the state [q, v, P1, P2]
    expected, actual = np.zeros(size), np.zeros(size)
    for _ in range(SAMPLES):
        x = random_state(robot, params.actuators, rng)
        u = rng.uniform(-12.0, 12.0, len(robot.valve_actuators))  # both valve directions
        t = rng.uniform(0.0, 3.0)
        generic_derivative(description, rb, positions, jacobians, generic_work, t, x, u, expected)
        plant_derivative(params, work, t, x, u, actual)
        assert np.array_equal(actual, expected), np.max(np.abs(actual - expected))


@pytest.mark.parametrize("name", ["leg", "planar3_twin"])
def test_derivative_kernel_is_bit_identical_when_chambers_cavitate(
    name, request, quiet_disturbances
):
    """Pressures around and below the vapour floor, with entrained air: the cavitation branches."""
    robot = request.getfixturevalue(name)
    description = build_plant(robot, actuator_arrays(robot), quiet_disturbances(robot),
                              air_fraction=1e-3)
    params = compile_plant(description)
    rb, positions, jacobians, generic_work = generic_scratch(description)
    work = make_workspace(params)
    rng = np.random.default_rng(11)
    n_v = len(robot.valve_actuators)
    size = 2 * robot.n + 2 * n_v
    expected, actual = np.zeros(size), np.zeros(size)
    floor, band = description.vapour_pressure, description.cavitation_band
    for _ in range(SAMPLES):
        x = random_state(robot, params.actuators, rng)
        x[2 * robot.n :] = rng.uniform(floor - band, floor + 3 * band, 2 * n_v)
        u = rng.uniform(-12.0, 12.0, n_v)
        generic_derivative(description, rb, positions, jacobians, generic_work, 0.1, x, u,
                           expected)
        plant_derivative(params, work, 0.1, x, u, actual)
        assert np.array_equal(actual, expected), np.max(np.abs(actual - expected))


def test_derivative_kernel_is_bit_identical_with_the_supply_model(leg, quiet_disturbances,
                                                                   faults_table):
    """Ps a state, a worn pump and a stuck relief valve: the supply's traced arithmetic."""
    from test_actuators_supply import pump_supply
    from test_plant_dynamics import SUPPLY_FAULTS

    dist = quiet_disturbances(leg, faults=faults_table(leg, *SUPPLY_FAULTS))
    description = build_plant(leg, actuator_arrays(leg), dist, supply=pump_supply())
    params = compile_plant(description)
    rb, positions, jacobians, generic_work = generic_scratch(description)
    work = make_workspace(params)
    rng = np.random.default_rng(12)
    size = 4 * leg.n + 1
    expected, actual = np.zeros(size), np.zeros(size)
    for _ in range(SAMPLES):
        x = np.concatenate([random_state(leg, params.actuators, rng), [rng.uniform(5e6, 2e7)]])
        u = rng.uniform(-12.0, 12.0, leg.n)
        generic_derivative(description, rb, positions, jacobians, generic_work, 0.1, x, u,
                           expected)
        plant_derivative(params, work, 0.1, x, u, actual)
        assert np.array_equal(actual, expected), np.max(np.abs(actual - expected))


@pytest.mark.parametrize("name", ROBOTS)
def test_kinematics_kernel_matches_pinocchio(name, request, quiet_disturbances):
    robot = request.getfixturevalue(name)
    params = quiet_plant(robot, quiet_disturbances)
    n, n_a, n_v = robot.n, len(robot.all_actuators), len(robot.valve_actuators)
    layout = kinematics_layout(n, n_a, n_v)
    rng = np.random.default_rng(11)
    for _ in range(50):
        q, v = random_positions(robot, rng), rng.uniform(-5.0, 5.0, n)
        out = evaluate_kinematics(params, q, v)
        blocks = {
            "M": (out[layout.mass : layout.bias].reshape(n, n), robot.mass_matrix(q)),
            "Cv+G": (out[layout.bias : layout.length], robot.coriolis(q, v) + robot.gravity(q)),
            "c": (out[layout.length : layout.jacobian], robot.valve_positions(q)),
            "J_a": (out[layout.jacobian : layout.end_effector_jacobian].reshape(n_v, n),
                    robot.valve_jacobian(q)),
            "J_ee": (out[layout.end_effector_jacobian : layout.cylinder_length].reshape(3, n),
                     robot.frame_jacobian(robot.end_effector, q)[:3]),
            "c_k": (out[layout.cylinder_length : layout.cylinder_jacobian],
                    robot.all_actuator_positions(q)),
            "J_a,k": (out[layout.cylinder_jacobian :].reshape(n_a, n),
                      robot.all_actuator_jacobian(q)),
        }
        for what, (actual, reference) in blocks.items():
            scale = np.max(np.abs(reference))
            np.testing.assert_allclose(actual, reference, rtol=0, atol=RTOL * scale, err_msg=what)


def test_parameters_are_runtime_inputs_and_masses_are_folded_in(
    leg, quiet_disturbances, faults_table
):
    quiet = quiet_plant(leg, quiet_disturbances)
    dist = disturbed(leg, quiet_disturbances, faults_table)
    nominal = compile_plant(build_plant(leg, actuator_arrays(leg), dist))
    loaded = compile_plant(build_plant(leg, actuator_arrays(leg, bulk_modulus_scale=0.5), dist))
    assert (loaded.kinematics, loaded.derivative) == (nominal.kinematics, nominal.derivative)
    assert not np.array_equal(loaded.parameters, nominal.parameters)
    # the fault channels a plant uses are part of its derivative kernel, not its kinematics
    assert loaded.kinematics == quiet.kinematics and loaded.derivative != quiet.derivative
    # the nominal model (faults of zero size, same layout) shares the true plant's kernels
    model = compile_plant(build_plant(leg, actuator_arrays(leg), quiet_layout(dist)))
    assert model.derivative == nominal.derivative
    assert np.array_equal(parameter_vector(loaded), loaded.parameters)
    heavier = compile_plant(build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg),
                          mass_scale=np.array([1.3, 0.8])))
    assert heavier.kinematics != quiet.kinematics and heavier.derivative != quiet.derivative


def test_kernel_sources_are_written_once(leg, quiet_disturbances, tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    quiet_plant(leg, quiet_disturbances)
    files = sorted((tmp_path / "kernels").glob("*.py"))
    assert [f.name.split("_")[2] for f in files] == ["derivative", "kinematics"]
    stamps = [f.stat().st_mtime_ns for f in files]
    quiet_plant(leg, quiet_disturbances)  # same robot: same files, not rewritten
    assert sorted((tmp_path / "kernels").glob("*.py")) == files
    assert [f.stat().st_mtime_ns for f in files] == stamps
    assert all("do not edit" in f.read_text() for f in files)


def test_a_damaged_kernel_source_is_rewritten(leg, quiet_disturbances, tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    quiet_plant(leg, quiet_disturbances)
    files = sorted((tmp_path / "kernels").glob("*.py"))
    texts = [f.read_text() for f in files]
    files[0].write_text(texts[0][:100])  # e.g. a disk filled up by another program
    quiet_plant(leg, quiet_disturbances)
    assert [f.read_text() for f in files] == texts


def test_unwritable_cache_is_a_clear_error(leg, quiet_disturbances, tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv(CACHE_ENV, str(blocker))
    with pytest.raises(HydftcError, match=f"cannot write the generated kernel .*{CACHE_ENV}"):
        quiet_plant(leg, quiet_disturbances)


def test_a_compiled_plant_holds_what_compiled_code_reads(leg, quiet_disturbances):
    description = quiet_description(leg, quiet_disturbances)
    params = compile_plant(description)
    shared = set(PlantParams._fields) & set(PlantDescription._fields)
    # valve: the workspace's state size and the Pinocchio reference plant's spool read it
    # cylinders: the end-stop check reads their strokes; the pressure check the cavitation floor
    # contacts: the workspace's contact parts and the recorded contact forces read them
    assert shared == {"actuators", "cylinders", "contacts", "disturbances", "orifice_transition",
                      "pressure_tolerance", "stop_at_limit", "valve", "vapour_pressure",
                      "cavitation_band", "air_fraction", "supply"}
    assert all(getattr(params, f) is getattr(description, f) for f in shared)
    again = compile_plant(description)  # same process: the same kernels
    assert (again.kinematics, again.derivative) == (params.kinematics, params.derivative)


def test_a_compiled_plant_is_neither_pickled_nor_changed(leg, quiet_disturbances):
    import pickle

    description = quiet_description(leg, quiet_disturbances)
    params = compile_plant(description)
    with pytest.raises(CompiledCodeError, match=r"valid in this process only.*PlantDescription"):
        pickle.dumps(params)
    with pytest.raises(CompiledCodeError, match=r"not changed \(derivative, kinematics\)"):
        params._replace(kinematics=12345, derivative=67890)  # as if from another process
    assert pickle.loads(pickle.dumps(description)).end_effector_frame == (
        description.end_effector_frame)


def _changes(description):
    """A runtime parameter and a folded constant changed with `_replace`."""
    act, tree = description.actuators, description.tree
    return {
        "supply pressure": description._replace(
            actuators=act._replace(supply_pressure=0.5 * act.supply_pressure)),
        "masses": description._replace(
            tree=scaled_masses(tree, np.full(tree.parent.shape[0], 1.3))),
    }


@pytest.mark.parametrize("change", ["supply pressure", "masses"])
def test_a_changed_description_compiles_to_its_own_kernels(leg, quiet_disturbances, change):
    description = quiet_description(leg, quiet_disturbances)
    original = compile_plant(description)
    changed_description = _changes(description)[change]
    changed = compile_plant(changed_description)
    rb, positions, jacobians, work = generic_scratch(changed_description)
    x, u = random_state(leg, changed.actuators, np.random.default_rng(3)), np.array([0.3, -0.2])
    expected, old, actual = np.zeros(x.size), np.zeros(x.size), np.zeros(x.size)
    generic_derivative(changed_description, rb, positions, jacobians, work, 0.0, x, u, expected)
    plant_derivative(original, make_workspace(original), 0.0, x, u, old)
    plant_derivative(changed, make_workspace(changed), 0.0, x, u, actual)
    assert not np.array_equal(old, expected)  # the change matters
    assert np.array_equal(actual, expected)


def test_pickled_scenario_runs_in_another_process(paper_config_path, tmp_path):
    """A scenario built here, pickled, and simulated in a fresh interpreter; its plant's
    description compiled there gives the same derivative, to the bit."""
    import pickle
    import subprocess
    import sys

    from hydftc.simulation import build_scenario, run_closed_loop
    from hydftc.simulation.config import load_config

    overrides = {"simulation.duration": 0.02, "metrics.healthy_window": [0.0, 0.01],
                 "metrics.faulty_window": [0.01, 0.02]}
    scenario = build_scenario(load_config(paper_config_path, overrides))
    x, u = scenario.initial_state, np.array([0.7, -0.4])  # [V]
    (tmp_path / "scenario.pkl").write_bytes(pickle.dumps((scenario, x, u)))
    script = (
        "import pickle, sys, numpy as np\n"
        "from hydftc.plant import compile_plant, make_workspace, plant_derivative\n"
        "from hydftc.simulation import run_closed_loop\n"
        "s, x, u = pickle.loads(open(sys.argv[1], 'rb').read())\n"
        "plant, out = compile_plant(s.plant), np.zeros(x.size)\n"
        "plant_derivative(plant, make_workspace(plant), 0.01, x, u, out)\n"
        "run = run_closed_loop(s, 'proposed').trace.position.ravel()\n"
        "np.save(sys.argv[2], np.concatenate([out, run]))\n"
    )
    subprocess.run([sys.executable, "-c", script, str(tmp_path / "scenario.pkl"),
                    str(tmp_path / "there.npy")], check=True, timeout=600)
    plant, out = compile_plant(scenario.plant), np.zeros(x.size)
    plant_derivative(plant, make_workspace(plant), 0.01, x, u, out)
    here = np.concatenate([out, run_closed_loop(scenario, "proposed").trace.position.ravel()])
    assert np.array_equal(np.load(tmp_path / "there.npy"), here)
