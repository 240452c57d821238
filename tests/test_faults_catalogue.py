"""Physics of every built-in fault type on cases with a known answer."""

import math

import numpy as np
import pytest

from hydftc.actuators import actuator_arrays
from hydftc.actuators.hydraulics import signed_root
from hydftc.plant import build_plant, compile_plant, make_workspace, plant_derivative

P1, P2 = 9e6, 6e6  # chamber pressures of the test state [Pa]


def rates(robot, quiet_disturbances, faults_table, u, *entries, t=2.0):
    """dP1/dt, dP2/dt (n,) at mid-range, at rest, with the given faults (onset 1 s, step)."""
    faults = faults_table(robot, *({"profile": "step", "onset": 1.0, **e} for e in entries))
    dist = quiet_disturbances(robot, faults=faults)
    params = compile_plant(build_plant(robot, actuator_arrays(robot), dist))
    n = robot.n
    q = 0.5 * (np.asarray(robot.q_min) + np.asarray(robot.q_max))
    x = np.concatenate([q, np.zeros(n), np.full(n, P1), np.full(n, P2)])
    out = np.zeros(4 * n)
    plant_derivative(params, make_workspace(params), t, x, np.asarray(u, dtype=float), out)
    return out[2 * n : 3 * n], out[3 * n :], params, make_workspace(params)


def chamber_volumes(params, work, robot):
    from hydftc.plant.dynamics import plant_kinematics

    n = robot.n
    q = 0.5 * (np.asarray(robot.q_min) + np.asarray(robot.q_max))
    plant_kinematics(params, work, q, np.zeros(n))
    act = params.actuators
    x = work.length - act.mid_length
    return act.volume_cap + act.area_cap * x, act.volume_rod - act.area_rod * x


def test_external_leakage_drains_one_chamber_to_tank(leg, quiet_disturbances, faults_table):
    c_e = 4e-10
    dp1, dp2, params, work = rates(
        leg, quiet_disturbances, faults_table, [0.0, 0.0],
        {"type": "external_leakage", "actuator": "knee_cylinder", "chamber": "cap",
         "magnitude": c_e},
    )
    base1, base2, *_ = rates(leg, quiet_disturbances, faults_table, [0.0, 0.0])
    act = params.actuators
    v1, _ = chamber_volumes(params, work, leg)
    transition = params.orifice_transition
    expected = -act.bulk_modulus[1] / v1[1] * c_e * signed_root(P1 - act.return_pressure[1],
                                                                 transition)
    assert dp1[1] - base1[1] == pytest.approx(expected, rel=1e-12)
    assert dp1[0] == base1[0] and list(dp2) == list(base2)
    # C_e sqrt(P_i - P_r) to 2.5e-5 for a pressure drop far above the transition
    assert expected == pytest.approx(-act.bulk_modulus[1] / v1[1] * c_e
                                     * math.sqrt(P1 - act.return_pressure[1]), rel=3e-5)


def test_rod_chamber_external_leakage(leg, quiet_disturbances, faults_table):
    dp1, dp2, params, work = rates(
        leg, quiet_disturbances, faults_table, [0.0, 0.0],
        {"type": "external_leakage", "actuator": "hip_cylinder", "chamber": "both",
         "magnitude": 1e-9},
    )
    base1, base2, *_ = rates(leg, quiet_disturbances, faults_table, [0.0, 0.0])
    act = params.actuators
    v1, v2 = chamber_volumes(params, work, leg)
    root = lambda p: signed_root(p - act.return_pressure[0], params.orifice_transition)  # noqa
    assert dp1[0] - base1[0] == pytest.approx(-act.bulk_modulus[0] / v1[0] * 1e-9 * root(P1))
    assert dp2[0] - base2[0] == pytest.approx(-act.bulk_modulus[0] / v2[0] * 1e-9 * root(P2))


def test_supply_drop_lowers_the_meter_in_pressure(leg, quiet_disturbances, faults_table):
    drop, u = 3e6, [2.0, 2.0]
    dp1, dp2, params, work = rates(
        leg, quiet_disturbances, faults_table, u,
        {"type": "supply_pressure_drop", "supply": "main", "actuator": "", "magnitude": drop},
    )
    base1, base2, *_ = rates(leg, quiet_disturbances, faults_table, u)
    act = params.actuators
    v1, _ = chamber_volumes(params, work, leg)
    root = lambda dp: signed_root(dp, params.orifice_transition)  # noqa
    for i in range(2):  # both actuators are on the one supply; the return side is unchanged
        flow_change = act.valve_gain[i] * u[i] * (root(act.supply_pressure[i] - drop - P1)
                                                 - root(act.supply_pressure[i] - P1))
        assert dp1[i] - base1[i] == pytest.approx(
            act.bulk_modulus[i] / v1[i] * flow_change, rel=1e-9)
        assert dp2[i] == base2[i]


def test_valve_gain_loss_scales_the_valve_flow(leg, quiet_disturbances, faults_table):
    u = [-3.0, 1.5]
    dp1, dp2, params, work = rates(
        leg, quiet_disturbances, faults_table, u,
        {"type": "valve_gain_loss", "actuator": "hip_cylinder", "magnitude": 0.6},
    )
    base1, base2, *_ = rates(leg, quiet_disturbances, faults_table, u)
    closed1, closed2, *_ = rates(leg, quiet_disturbances, faults_table, [0.0, 0.0])
    for dp, base, closed in ((dp1, base1, closed1), (dp2, base2, closed2)):
        # the valve's share of the rate scales by the factor, the leakage share stays
        assert dp[0] - closed[0] == pytest.approx(0.6 * (base[0] - closed[0]), rel=1e-9)
        assert dp[1] == base[1]


def test_valve_bias_is_an_offset_on_the_command(leg, quiet_disturbances, faults_table):
    dp1, dp2, *_ = rates(
        leg, quiet_disturbances, faults_table, [0.5, -1.0],
        {"type": "valve_bias", "actuator": "knee_cylinder", "magnitude": 0.4},
    )
    shifted1, shifted2, *_ = rates(leg, quiet_disturbances, faults_table, [0.5, -0.6])
    assert list(dp1) == list(shifted1) and list(dp2) == list(shifted2)


def test_no_effect_before_onset(leg, quiet_disturbances, faults_table):
    entry = {"type": "valve_bias", "actuator": "knee_cylinder", "magnitude": 0.4}
    dp1, dp2, *_ = rates(leg, quiet_disturbances, faults_table, [0.5, -1.0], entry, t=0.5)
    base1, base2, *_ = rates(leg, quiet_disturbances, faults_table, [0.5, -1.0])
    assert list(dp1) == list(base1) and list(dp2) == list(base2)


def test_a_fault_names_a_valve_not_a_cylinder_of_a_group(planar3_twin, faults_table):
    """A cylinder of a valve group shares the group's pressures: its faults are the group's."""
    from hydftc.core.errors import ConfigError

    table = faults_table(planar3_twin, {"actuator": "valve2", "profile": "step", "onset": 0.0,
                                        "final": 1e-9})
    assert table is not None
    with pytest.raises(ConfigError, match=r"faults\[0\]\.actuator = 'cylinder2a' .* actuators "
                       r"of planar3_twin: cylinder1, valve2, cylinder3 \('cylinder2a' is a "
                       r"cylinder of valve group 'valve2', whose one pressure pair makes its "
                       r"faults the group's"):
        faults_table(planar3_twin, {"actuator": "cylinder2a", "profile": "step", "onset": 0.0,
                                    "final": 1e-9})
