"""f1, f2, f3 of eq. (11) against their definitions and against the plant's pressure dynamics."""

import math

import numpy as np
import pytest

from hydftc.actuators import (
    actuator_arrays,
    leakage_regressor,
    motion_and_leakage_rate,
    stiffness,
    valve_authority,
)
from hydftc.plant import (
    build_plant,
    compile_plant,
    make_workspace,
    plant_derivative,
    plant_kinematics,
)

C_T = 1.0e-9  # leakage fault coefficient used for the consistency check [m^3/(s sqrt(Pa))]


def random_state(robot, act, rng, margin=1.5e6):
    n = robot.n
    lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    q = mid + rng.uniform(-0.6, 0.6, n) * half
    v = rng.uniform(-2.0, 2.0, n)
    p1 = rng.uniform(act.return_pressure + margin, act.supply_pressure - margin)
    p2 = rng.uniform(act.return_pressure + margin, act.supply_pressure - margin)
    return np.concatenate([q, v, p1, p2])


@pytest.mark.parametrize("seed", range(3))
def test_terms_equal_eq11(leg, seed):
    rng = np.random.default_rng(seed)
    act = actuator_arrays(leg)
    for _ in range(50):
        i = int(rng.integers(leg.n))
        c = act.mid_length[i] + rng.uniform(-0.02, 0.02)
        c_dot = rng.uniform(-0.1, 0.1)
        p1, p2 = rng.uniform(act.return_pressure[i], act.supply_pressure[i], 2)
        v1 = act.volume_cap[i] + act.area_cap[i] * (c - act.mid_length[i])
        v2 = act.volume_rod[i] - act.area_rod[i] * (c - act.mid_length[i])
        s1 = act.area_cap[i] * act.bulk_modulus[i] / v1
        s2 = act.area_rod[i] * act.bulk_modulus[i] / v2
        assert stiffness(act, i, c) == pytest.approx((s1, s2), rel=1e-12)
        ps, pr, k = act.supply_pressure[i], act.return_pressure[i], act.valve_gain[i]
        f1_pos = k * (s1 * math.sqrt(ps - p1) + s2 * math.sqrt(p2 - pr))
        f1_neg = k * (s1 * math.sqrt(p1 - pr) + s2 * math.sqrt(ps - p2))
        assert valve_authority(act, i, c, p1, p2, True) == pytest.approx(f1_pos, rel=1e-12)
        assert valve_authority(act, i, c, p1, p2, False) == pytest.approx(f1_neg, rel=1e-12)
        c0 = act.leakage_nominal[i]
        f2 = s1 * (act.area_cap[i] * c_dot + c0 * (p1 - p2)) + s2 * (
            act.area_rod[i] * c_dot + c0 * (p1 - p2))
        assert motion_and_leakage_rate(act, i, c, c_dot, p1, p2) == pytest.approx(f2, rel=1e-12)
        f3 = (s1 + s2) * math.copysign(math.sqrt(abs(p1 - p2)), p1 - p2)
        assert leakage_regressor(act, i, c, p1, p2) == pytest.approx(f3, rel=1e-12)


def test_roots_clipped_outside_pressure_range(leg):
    act = actuator_arrays(leg)
    ps = act.supply_pressure[0]
    # P1 above supply: the supply->chamber-1 root is clipped to zero, not NaN.
    value = valve_authority(act, 0, act.mid_length[0], ps + 1e5, 5e6, True)
    assert math.isfinite(value) and value > 0.0


@pytest.mark.parametrize("name", ["leg", "planar3", "planar3_rotary"])
def test_force_rate_consistent_with_plant(request, quiet_disturbances, faults_table, name):
    """A1 dP1/dt - A2 dP2/dt of the plant = f1 u - f2 - f3 C_t (nominal plant, plain roots)."""
    robot = request.getfixturevalue(name)
    act = actuator_arrays(robot)
    n = robot.n
    dist = quiet_disturbances(robot, faults=faults_table(robot, *(
        {"type": "internal_leakage", "actuator": a.name, "profile": "step", "onset": 0.0,
         "magnitude": C_T} for a in robot.valve_actuators)))
    params = compile_plant(build_plant(robot, act, dist))
    work = make_workspace(params)
    rng = np.random.default_rng(7)
    out = np.zeros(4 * n)
    checked = 0
    for _ in range(100):
        x = random_state(robot, act, rng)
        u = rng.uniform(-10.0, 10.0, n)
        p1, p2 = x[2 * n : 3 * n], x[3 * n :]
        if np.min(np.abs(p1 - p2)) < 1e6:  # keep away from the regularised roots' zero
            continue
        checked += 1
        plant_derivative(params, work, 0.5, x, u, out)
        plant_kinematics(params, work, x[:n], x[n : 2 * n])  # the derivative keeps its own
        c_dot = work.jacobian @ x[n : 2 * n]
        for i in range(n):
            c = work.length[i]
            force_rate = act.area_cap[i] * out[2 * n + i] - act.area_rod[i] * out[3 * n + i]
            model = (
                valve_authority(act, i, c, p1[i], p2[i], u[i] >= 0.0) * u[i]
                - motion_and_leakage_rate(act, i, c, c_dot[i], p1[i], p2[i])
                - leakage_regressor(act, i, c, p1[i], p2[i]) * C_T
            )
            scale = abs(valve_authority(act, i, c, p1[i], p2[i], u[i] >= 0.0) * u[i]) + abs(model)
            assert abs(force_rate - model) <= 1e-3 * scale, (i, force_rate, model)
    assert checked > 20
