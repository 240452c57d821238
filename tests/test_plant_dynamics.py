"""The compiled plant derivative against the Pinocchio oracle derivative."""

import numpy as np
import pytest

from hydftc.actuators import actuator_arrays, cylinder_arrays, valve_flows
from hydftc.actuators.valve import ValveDynamics
from hydftc.faults import parse_faults
from hydftc.model import load_robot
from hydftc.plant import (
    build_plant,
    compile_plant,
    make_workspace,
    oracle_derivative,
    plant_derivative,
)
from hydftc.scenario import PROFILE_CODES
from hydftc.simulation.config import load_config
from hydftc.simulation.setup import build_disturbances

RTOL = 1e-9  # compiled vs Pinocchio, relative to each block's magnitude


TURNS = 3.0  # a continuous joint's angle is drawn over +-0.4 x 3 turns: beyond +-pi


def random_state(robot, act, rng):
    n = robot.n
    turns = np.where(robot.continuous, TURNS, 1.0)  # (n,)
    lo, hi = robot.range_min * turns, robot.range_max * turns  # the limits on bounded joints
    q = 0.5 * (lo + hi) + rng.uniform(-0.4, 0.4, n) * (hi - lo)
    v = rng.uniform(-3.0, 3.0, n)
    # Pressures slightly beyond [Pr, Ps] too: the regularised roots must agree there as well.
    p1 = rng.uniform(act.return_pressure - 2e5, act.supply_pressure + 2e5)
    p2 = rng.uniform(act.return_pressure - 2e5, act.supply_pressure + 2e5)
    return np.concatenate([q, v, p1, p2])


PLANT_FAULTS = (  # one of every plant fault type, on every actuator, from t = 0
    {"type": "internal_leakage", "magnitude": 1e-9},
    {"type": "external_leakage", "chamber": "both", "magnitude": 4e-10},
    {"type": "supply_pressure_drop", "magnitude": 2e6},
    {"type": "valve_gain_loss", "magnitude": 0.7},
    {"type": "valve_bias", "magnitude": 0.3},
)


def every_plant_fault(robot, faults_table):
    return faults_table(robot, *(
        {"actuator": a.name, "profile": "step", "onset": 0.0, **entry}
        for a in robot.valve_actuators for entry in PLANT_FAULTS))


def disturbed(robot, quiet_disturbances, faults_table):
    """Every disturbance and every plant fault type switched on, with made-up magnitudes."""
    n = robot.n
    act = actuator_arrays(robot)
    return quiet_disturbances(
        robot,
        joint_viscous=np.full(n, 3.0), joint_coulomb=np.full(n, 2.0), joint_velocity_scale=0.5,
        actuator_viscous=np.full(len(robot.all_actuators), 40.0),
        actuator_coulomb=np.full(len(robot.all_actuators), 3.0),
        actuator_velocity_scale=0.05,
        force=np.array([10.0, 5.0, -20.0]), force_kind=PROFILE_CODES["exponential"],
        force_rate=1.0,
        matched_amplitude=np.tile([3.75e7, 1.25e7], (len(robot.valve_actuators), 1)),
        matched_omega=np.array([2 * np.pi / 3, 4 * np.pi / 3]), matched_phase=np.zeros(2),
        matched_to_p1=0.5 / act.area_cap, matched_to_p2=-0.5 / act.area_rod,
        faults=every_plant_fault(robot, faults_table),
    )


def state_blocks(n, n_v):
    """The slices of q, v (n each), P1, P2 (n_v each) in a plant state."""
    return (slice(0, n), slice(n, 2 * n), slice(2 * n, 2 * n + n_v),
            slice(2 * n + n_v, 2 * n + 2 * n_v))


def max_block_error(robot, params, seed, samples=30):
    n, n_v = robot.n, len(robot.valve_actuators)
    work = make_workspace(params)
    ref_work = make_workspace(params)
    rng = np.random.default_rng(seed)
    out = np.zeros(2 * n + 2 * n_v)
    worst = 0.0
    for _ in range(samples):
        x = random_state(robot, params.actuators, rng)
        u = rng.uniform(-12.0, 12.0, n_v)
        t = rng.uniform(0.0, 3.0)
        plant_derivative(params, work, t, x, u, out)
        expected = oracle_derivative(robot, params, ref_work, t, x, u)
        for part in state_blocks(n, n_v):
            scale = np.max(np.abs(expected[part])) + 1e-12
            worst = max(worst, np.max(np.abs(out[part] - expected[part])) / scale)
    return worst


def test_leg_paper_disturbances(leg, paper_config_path):
    config = load_config(paper_config_path, {"faults": [
        {"actuator": "hip_cylinder", "profile": "step", "onset": 0.0, "final": 1.5e-9}]})
    act = actuator_arrays(leg)
    faults = parse_faults(config["faults"])
    params = compile_plant(build_plant(leg, act, build_disturbances(config, leg, act, faults)))
    worst = max_block_error(leg, params, seed=0)
    print(f"leg: max relative error compiled vs oracle {worst:.2e}")
    assert worst < RTOL


@pytest.mark.parametrize(
    "name", ["leg", "planar3", "planar3_rotary", "planar3_across", "planar3_machine",
             "planar3_continuous", "excavator", "planar3_twin", "planar3_each"]
)
def test_compiled_matches_the_oracle(request, quiet_disturbances, faults_table, name):
    robot = request.getfixturevalue(name)
    dist = disturbed(robot, quiet_disturbances, faults_table)
    params = compile_plant(build_plant(robot, actuator_arrays(robot), dist))
    worst = max_block_error(robot, params, seed=1)
    print(f"{name}: max relative error compiled vs oracle {worst:.2e}")
    assert worst < RTOL


def test_rotary_with_offset_mid_range(tmp_path, test_robots_dir, quiet_disturbances,
                                      faults_table):
    """A rotary joint whose range is not centred on 0 (c = q, V1 = V01 + A1 (q - q_mid))."""
    text = (test_robots_dir / "planar3_rotary.urdf").read_text()
    lines = text.splitlines()
    # The third <limit> belongs to j3: shift its range to [-0.5, 1.5] (mid-range 0.5 rad).
    limit_lines = [k for k, line in enumerate(lines) if "<limit" in line]
    lines[limit_lines[2]] = lines[limit_lines[2]].replace(
        'lower="-1.0" upper="1.0"', 'lower="-0.5" upper="1.5"')
    path = tmp_path / "planar3_rotary_offset.urdf"
    path.write_text("\n".join(lines))
    robot = load_robot(path)
    assert robot.q_min[2] == -0.5
    dist = disturbed(robot, quiet_disturbances, faults_table)
    params = compile_plant(build_plant(robot, actuator_arrays(robot), dist))
    assert max_block_error(robot, params, seed=2) < RTOL


def pressure_rates_at(robot, act, q, rates, u, quiet_disturbances):
    """dP1/dt (n,) [Pa/s] of the quiet compiled plant at q, v = rates, P1 = 8, P2 = 6 MPa, u."""
    params = compile_plant(build_plant(robot, act, quiet_disturbances(robot)))
    n = robot.n
    x = np.concatenate([q, rates, np.full(n, 8e6), np.full(n, 6e6)])
    out = np.zeros(4 * n)
    plant_derivative(params, make_workspace(params), 0.0, x, u, out)
    return out[2 * n : 3 * n]


def test_pressure_rates_depend_on_plant_volumes(planar3_rotary, quiet_disturbances):
    """The rotary chamber volumes are V01, V02 at mid-range (c - mid_length = 0)."""
    robot = planar3_rotary
    act = actuator_arrays(robot)
    q = 0.5 * (np.asarray(robot.q_min) + np.asarray(robot.q_max))
    rate = pressure_rates_at(robot, act, q, np.array([0.0, 0.0, 0.5]), np.zeros(3),
                             quiet_disturbances)[2]  # rotary rate 0.5 rad/s  # fmt: skip
    leak = act.leakage_nominal[2] * 2e6
    expected = act.bulk_modulus[2] / act.volume_cap[2] * (-act.area_cap[2] * 0.5 - leak)
    assert rate == pytest.approx(expected, rel=1e-9)


def test_time_terms_cache_matches_fresh_workspace(leg, quiet_disturbances, faults_table):
    """Per-time caching of F_d, C_t and f: a reused workspace equals a fresh one."""
    dist = disturbed(leg, quiet_disturbances, faults_table)
    params = compile_plant(build_plant(leg, actuator_arrays(leg), dist))
    reused = make_workspace(params)
    rng = np.random.default_rng(3)
    out, fresh_out = np.zeros(4 * leg.n), np.zeros(4 * leg.n)
    for t in (0.5, 0.5, 1.25, 0.5, 2.0):
        x = random_state(leg, params.actuators, rng)
        u = rng.uniform(-10.0, 10.0, leg.n)
        plant_derivative(params, reused, t, x, u, out)
        plant_derivative(params, make_workspace(params), t, x, u, fresh_out)
        np.testing.assert_array_equal(out, fresh_out)


def test_motor_chamber_volumes_do_not_follow_the_angle(planar3_machine, quiet_disturbances):
    """A hydraulic motor's pressure rates are the same at any angle (constant volumes)."""
    robot = planar3_machine
    act = actuator_arrays(robot)
    q = 0.5 * (np.asarray(robot.q_min) + np.asarray(robot.q_max))
    rates = []
    for angle in (robot.q_min[0], q[0], robot.q_max[0]):  # motor at 0.5 rad/s, u = 1 V
        q[0] = angle
        rates.append(pressure_rates_at(robot, act, q, np.array([0.5, 0.0, 0.0]), np.ones(3),
                                       quiet_disturbances)[0])  # fmt: skip
    assert rates[0] == rates[1] == rates[2]
    leak = act.leakage_nominal[0] * 2e6
    flow = act.valve_gain[0] * 1.0 * np.sqrt(20e6 - 8e6)  # meter-in orifice [m^3/s]
    expected = act.bulk_modulus[0] / 2e-5 * (flow - 2.5e-5 * 0.5 - leak)
    assert rates[0] == pytest.approx(expected, rel=1e-4)  # regularised root: 2.5e-5 rel.


def test_spool_states_match_the_oracle(leg, quiet_disturbances, faults_table):
    """With the second-order spool and a deadband, the kernel matches the oracle in all six
    blocks; the spool rows are the closed form of the spool's ODE."""
    dist = disturbed(leg, quiet_disturbances, faults_table)
    valves = ValveDynamics(True, np.array([1600.0, 1200.0]), np.array([0.5, 0.7]),
                           np.array([0.2, 0.0]))  # fmt: skip
    params = compile_plant(build_plant(leg, actuator_arrays(leg), dist, valves=valves))
    work, ref_work = make_workspace(params), make_workspace(params)
    rng = np.random.default_rng(3)
    n = leg.n
    for _ in range(20):
        spool = rng.uniform(-12.0, 12.0, n)
        rate = rng.uniform(-2e4, 2e4, n)
        x = np.concatenate([random_state(leg, params.actuators, rng), spool, rate])
        u = rng.uniform(-12.0, 12.0, n)
        out = np.zeros(6 * n)
        plant_derivative(params, work, 0.5, x, u, out)
        expected = oracle_derivative(leg, params, ref_work, 0.5, x, u)
        for block in range(6):
            part = slice(block * n, (block + 1) * n)
            scale = np.max(np.abs(expected[part])) + 1e-12
            assert np.max(np.abs(out[part] - expected[part])) / scale < RTOL
        np.testing.assert_array_equal(out[4 * n : 5 * n], rate)
        np.testing.assert_allclose(out[5 * n :], valves.natural_frequency**2 * (u - spool)
                                   - 2 * valves.damping_ratio * valves.natural_frequency * rate,
                                   rtol=1e-12)  # fmt: skip


SUPPLY_FAULTS = ({"type": "pump_wear", "magnitude": 0.7, "profile": "step", "onset": 0.0},
                 {"type": "relief_stuck_open", "magnitude": 0.3, "profile": "step",
                  "onset": 0.0})


@pytest.mark.parametrize("second_order", [False, True])
def test_supply_model_matches_the_oracle(leg, quiet_disturbances, faults_table, second_order):
    """Ps as the state's last entry, with a worn pump and a relief valve stuck open, chamber
    pressures around the cavitation floor and entrained air: kernel = oracle, and the supply
    row is the closed form of the supply's balance."""
    from test_actuators_supply import pump_supply

    from hydftc.actuators.supply import supply_pressure_rate

    dist = quiet_disturbances(leg, faults=faults_table(leg, *SUPPLY_FAULTS))
    valves = ValveDynamics(second_order, np.array([1600.0, 1200.0]), np.array([0.5, 0.7]),
                           np.zeros(2))
    supply = pump_supply()
    params = compile_plant(build_plant(leg, actuator_arrays(leg), dist, valves=valves,
                                       supply=supply, air_fraction=1e-3))
    work, ref_work = make_workspace(params), make_workspace(params)
    rng = np.random.default_rng(4)
    n = leg.n
    spools = 2 * n if second_order else 0
    for k in range(20):
        x = random_state(leg, params.actuators, rng)
        if k % 2:  # the cavitation floor's band and below
            x[2 * n :] = rng.uniform(-5e4, 2e5, 2 * n)
        ps = rng.uniform(8e6, 18e6)
        x = np.concatenate([x, rng.uniform(-1.0, 1.0, spools), [ps]])
        u = rng.uniform(-12.0, 12.0, n)
        out = np.zeros(x.shape[0])
        plant_derivative(params, work, 0.5, x, u, out)
        expected = oracle_derivative(leg, params, ref_work, 0.5, x, u)
        for part in (*state_blocks(n, n), slice(4 * n, x.shape[0])):
            scale = np.max(np.abs(expected[part])) + 1e-12
            assert np.max(np.abs(out[part] - expected[part])) / scale < RTOL
        # the valves draw from the supply port: P -> A for u >= 0, P -> B below
        act = params.actuators
        drawn = 0.0
        for i in range(n):
            command = x[4 * n + i] if second_order else u[i]  # what the orifices see [V]
            q1, q2 = valve_flows(command, x[2 * n + i], x[3 * n + i], act.valve_gain[i], ps,
                                 act.return_pressure[i], params.orifice_transition)
            drawn += q1 if command >= 0.0 else -q2
        assert out[-1] == pytest.approx(supply_pressure_rate(ps, drawn, supply, 0.7, 0.3),
                                        rel=1e-12, abs=1e-3)


def test_ideal_valve_keeps_the_four_block_kernel(leg, quiet_disturbances):
    """The paper's ideal valve: no spool state, and the same kernel source as before the valve
    model existed (valve arrays are structure, not runtime parameters)."""
    from hydftc.plant.kernels import derivative_source

    params = build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg))
    assert params.valve.second_order is False and make_workspace(params).stage.shape == (8,)
    spooled = params._replace(valve=params.valve._replace(second_order=True))
    assert derivative_source(params) != derivative_source(spooled)
    assert "out[11]" not in derivative_source(params) and "out[11]" in derivative_source(spooled)


EQUIVALENT_RTOL = 1e-12  # twin cylinders vs their equivalent: areas a few ulps apart


def _friction_per_cylinder(robot, quiet_disturbances, faults_table):
    """`disturbed` with each cylinder's own friction (the twins' halves sum to planar3's)."""
    cylinders = cylinder_arrays(robot)
    return disturbed(robot, quiet_disturbances, faults_table)._replace(
        actuator_viscous=cylinders.viscous_friction, actuator_coulomb=cylinders.coulomb_friction)


def test_twin_cylinders_on_one_valve_equal_their_equivalent_cylinder(
    planar3_twin, planar3, quiet_disturbances, faults_table
):
    """Mirrored identical cylinders on one valve: the dynamics of one of twice their areas.

    planar3_twin's valve2 (cylinder2a, cylinder2b) against planar3's cylinder2 (A75), with every
    disturbance and plant fault on: the same derivative to 1e-12 of each block's size.
    """
    plants = [compile_plant(build_plant(robot, actuator_arrays(robot),
                                        _friction_per_cylinder(robot, quiet_disturbances,
                                                               faults_table)))
              for robot in (planar3_twin, planar3)]
    rng = np.random.default_rng(4)
    n = planar3.n
    outs = [np.zeros(4 * n), np.zeros(4 * n)]
    for _ in range(30):
        x = random_state(planar3, plants[1].actuators, rng)
        u = rng.uniform(-10.0, 10.0, n)
        t = rng.uniform(0.0, 3.0)
        for params, out in zip(plants, outs, strict=True):
            plant_derivative(params, make_workspace(params), t, x, u, out)
        for block in range(4):
            part = slice(block * n, (block + 1) * n)
            scale = np.max(np.abs(outs[1][part]))
            np.testing.assert_allclose(outs[0][part], outs[1][part], rtol=0,
                                       atol=EQUIVALENT_RTOL * scale)


# A valve for each twin (planar3_each) against their shared valve (planar3_twin): each valve has
# half the group's flow gain, so with equal commands and equal pressures each twin's chambers
# see the same rates as the group's summed chambers. Same terms, summed in another order:
# round-off only (measured: 0.0, bit-identical on these samples).
EACH_RTOL = 1e-12


def test_a_valve_each_with_equal_commands_equals_the_shared_valve(
    planar3_each, planar3_twin, quiet_disturbances, faults_table
):
    """planar3_each with u_2a = u_2b and P_2a = P_2b: planar3_twin's derivative, every
    disturbance on, and the twins' pressure rates equal.

    Each twin takes half of what acts on the group: half its leak coefficient and half its
    matched force rate f (the same pressure rates on half the area and volume).
    """
    plants = []
    for robot, share in ((planar3_each, np.array([1.0, 0.5, 0.5, 1.0])),
                         (planar3_twin, np.ones(3))):
        dist = _friction_per_cylinder(robot, quiet_disturbances, faults_table)
        dist = dist._replace(
            matched_amplitude=dist.matched_amplitude * share[:, None],
            faults=faults_table(robot, *({"actuator": a.name, "profile": "step", "onset": 0.0,
                                          "final": 2e-9 * s}
                                         for a, s in zip(robot.valve_actuators, share,
                                                         strict=True))))
        plants.append(compile_plant(build_plant(robot, actuator_arrays(robot), dist)))
    rng = np.random.default_rng(7)
    twin = [0, 1, 1, 2]  # valve of planar3_twin each valve of planar3_each copies
    n = planar3_twin.n
    outs = [np.zeros(14), np.zeros(12)]
    for _ in range(30):
        x = random_state(planar3_twin, plants[1].actuators, rng)  # (12,)
        u = rng.uniform(-10.0, 10.0, 3)
        t = rng.uniform(0.0, 3.0)
        x_each = np.concatenate([x[:2 * n], x[2 * n:3 * n][twin], x[3 * n:][twin]])  # (14,)
        plant_derivative(plants[0], make_workspace(plants[0]), t, x_each, u[twin], outs[0])
        plant_derivative(plants[1], make_workspace(plants[1]), t, x, u, outs[1])
        for each, shared in zip(state_blocks(3, 4), state_blocks(3, 3), strict=True):
            expected = outs[1][shared]
            got = outs[0][each] if each.stop - each.start == 3 else outs[0][each][[0, 1, 3]]
            np.testing.assert_allclose(got, expected, rtol=0,
                                       atol=EACH_RTOL * np.max(np.abs(expected)))
        np.testing.assert_array_equal(outs[0][7], outs[0][8])  # dP1 of the twins
