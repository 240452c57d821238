"""Valve groups: twin cylinders on one valve, their equivalent actuator, the load-time errors."""

import numpy as np
import pytest
from test_model_robot import edited_copy

from hydftc.core.errors import ModelError
from hydftc.model import load_robot

# Two identical cylinders of half the areas against planar3's one (the bore is a decimal
# sqrt 2 apart): areas agree to a few ulps, lengths and J_a rows exactly (mirrored pins).
AREA_RTOL = 1e-15

VALVE = '<hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>'
MEMBER_B = '<hydftc:actuator name="cylinder2b" joint="j2" type="cylinder" valve="valve2">'
PIVOTS_B = '<hydftc:pivots base="cyl2b_base" rod="cyl2b_rod"/>'
SUPPLY = ('<hydftc:supply pressure="20e6" return_pressure="5e5"/>\n'  # cylinder2a's: the first
          '    <hydftc:fluid bulk_modulus="1.4e9"/>\n    <hydftc:leakage nominal="1e-15"/>')


def test_twin_cylinders_form_one_valve(planar3_twin, planar3):
    robot = planar3_twin
    assert [c.name for c in robot.all_actuators] == ["cylinder1", "cylinder2a", "cylinder2b",
                                                 "cylinder3"]
    assert [a.name for a in robot.valve_actuators] == ["cylinder1", "valve2", "cylinder3"]
    assert robot.valve_groups.valve_of == (0, 1, 1, 2)
    assert robot.valve_groups.members == ((0,), (1, 2), (3,))
    assert robot.valve_groups.weight == (1.0, 0.5, 0.5, 1.0)
    assert robot.valve_groups.labels(robot.all_actuators) == (
        "cylinder1", "valve2 (cylinder2a, cylinder2b)", "cylinder3")
    b = robot.all_actuators[2]
    assert (b.flow_gain, b.spool_gain, b.u_min, b.u_max) == (4.65e-4, 3e-6, -10.0, 10.0)
    twin, single = robot.valve_actuators[1], planar3.valve_actuators[1]
    for field in ("area_cap", "area_rod", "volume_cap", "volume_rod", "leakage_nominal",
                  "viscous_friction", "coulomb_friction", "mid_length", "stroke"):
        assert getattr(twin, field) == pytest.approx(getattr(single, field), rel=AREA_RTOL), field
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = rng.uniform(robot.q_min, robot.q_max)
        lengths = robot.all_actuator_positions(q)  # (4,)
        assert lengths[1] == lengths[2]  # mirrored pins
        np.testing.assert_array_equal(robot.valve_positions(q), planar3.valve_positions(q))
        np.testing.assert_array_equal(robot.valve_jacobian(q), planar3.valve_jacobian(q))
        assert robot.all_actuator_jacobian(q).shape == (4, 3)


BAD_GROUPS = {
    "second_valve": (
        {PIVOTS_B: PIVOTS_B + VALVE},
        r"planar3_twin.urdf: <hydftc:valve> of actuator 'cylinder2b': a second <hydftc:valve> "
        r"in valve group 'valve2' \(declared on actuator 'cylinder2a'\); allowed: one",
    ),
    "supply": (
        {SUPPLY: SUPPLY.replace('pressure="20e6"', 'pressure="21e6"')},
        r"<hydftc:supply> of actuator 'cylinder2b': attribute 'pressure' = 20000000.0 Pa must "
        r"be 21000000.0 Pa, the value of actuator 'cylinder2a' \(one valve group has one supply",
    ),
    "two_joints": (
        {MEMBER_B: MEMBER_B.replace('joint="j2"', 'joint="j3"')},
        r"<hydftc:actuator> 'cylinder2b': attribute 'valve' = 'valve2' joins actuator "
        r"'cylinder2a' on joint 'j2' from joint 'j3'; allowed: actuators of one joint",
    ),
    "actuator_name": (
        {'valve="valve2">': 'valve="cylinder3">', MEMBER_B: MEMBER_B.replace("valve2",
                                                                              "cylinder3")},
        r"<hydftc:actuator> 'cylinder2a': attribute 'valve' = 'cylinder3' is the name of an "
        r"actuator; allowed: a valve group name no actuator has",
    ),
    "type": (
        {MEMBER_B: MEMBER_B.replace('type="cylinder"', 'type="rotary"'),
         PIVOTS_B: '<hydftc:rotary displacement="1e-5" volume_cap="8e-6" volume_rod="5.5e-6"/>',
         '    <hydftc:cylinder bore="0.014142135623730949" rod="0.00848528137423857" stroke="0.085"'
         ' retracted_length="0.21"\n                     volume_cap="8e-6" volume_rod="5.5e-6"/>'
         '\n    <hydftc:supply': "    <hydftc:supply"},
        r"<hydftc:actuator> 'cylinder2b': attribute 'type' = 'rotary' in valve group 'valve2' of "
        r"type 'cylinder' \(actuator 'cylinder2a'\); allowed: one type per valve group",
    ),
}


@pytest.mark.parametrize("case", list(BAD_GROUPS))
def test_bad_valve_group_is_one_line_error(case, tmp_path, test_robots_dir):
    edits, match = BAD_GROUPS[case]
    path = edited_copy(tmp_path, test_robots_dir / "planar3_twin.urdf", edits)
    with pytest.raises(ModelError, match=match) as info:
        load_robot(path)
    assert "\n" not in str(info.value)


def test_a_group_without_its_valve_is_refused(tmp_path, test_robots_dir):
    text = (test_robots_dir / "planar3_twin.urdf").read_text()
    start = text.index('<hydftc:actuator name="cylinder2a"')
    valve = text.index("<hydftc:valve ", start)
    path = tmp_path / "planar3_twin.urdf"
    path.write_text(text[:valve] + text[text.index("\n", valve) + 1:])
    with pytest.raises(ModelError, match=r"<hydftc:actuator> 'cylinder2a': attribute 'valve' = "
                       r"'valve2' names a valve group \(cylinder2a, cylinder2b\) with no "
                       r"<hydftc:valve>; allowed: exactly one <hydftc:valve>"):
        load_robot(path)


def test_a_valve_for_each_twin_cylinder_loads(tmp_path, test_robots_dir, planar3_each):
    """planar3_twin without its group, each twin with its own <hydftc:valve>: n_v = 4 > n = 3.

    Each valve is its cylinder (no equivalent actuator), in joint order, and J_v = J_a: the
    twins' two equal rows (A106: full column rank kept).
    """
    edits = {' valve="valve2">': ">", MEMBER_B: MEMBER_B.replace(' valve="valve2"', ""),
             PIVOTS_B: PIVOTS_B + VALVE}
    robot = load_robot(edited_copy(tmp_path, test_robots_dir / "planar3_twin.urdf", edits))
    for each in (robot, planar3_each):
        assert each.n == 3 and len(each.valve_actuators) == 4
        assert each.valve_actuators == each.all_actuators
        assert [a.name for a in each.valve_actuators] == ["cylinder1", "cylinder2a", "cylinder2b",
                                                    "cylinder3"]
        assert each.valve_groups.valve_of == (0, 1, 2, 3) and each.valve_groups.weight == (1.0,) * 4
        q = np.array([0.2, 1.1, -0.3])  # [rad]
        jac = each.valve_jacobian(q)  # (4, 3)
        np.testing.assert_array_equal(jac, each.all_actuator_jacobian(q))
        np.testing.assert_array_equal(jac[1], jac[2])


def test_a_robot_without_groups_has_one_cylinder_per_valve(leg):
    assert leg.all_actuators == leg.valve_actuators
    assert leg.valve_groups.members == ((0,), (1,)) and leg.valve_groups.weight == (1.0, 1.0)


def test_a_valve_group_shares_its_force_equally(planar3_twin):
    """Identical twins on one pressure pair: each carries half the virtual actuator's force.

    The controller's allocation of a group (one virtual actuator, its J_v row the A1-weighted
    mean of the members'): J_v^T F_v is the members' sum of J_a,k^T F_k with F_k = F_v / 2.
    """
    robot = planar3_twin
    q, p1, p2 = np.array([0.2, 1.1, -0.3]), 12e6, 4e6  # [rad], [Pa], [Pa]
    virtual = robot.valve_actuators[1]
    force = virtual.area_cap * p1 - virtual.area_rod * p2  # [N]
    shares = [c.area_cap * p1 - c.area_rod * p2 for c in robot.all_actuators[1:3]]  # [N]
    assert shares[0] == shares[1] == pytest.approx(force / 2.0, rel=AREA_RTOL)
    members, valves = robot.all_actuator_jacobian(q), robot.valve_jacobian(q)
    torque = members[1] * shares[0] + members[2] * shares[1]  # (3,) [N m]
    np.testing.assert_allclose(valves[1] * force, torque, rtol=1e-14, atol=0.0)


def test_members_pushing_against_each_other_are_refused(tmp_path, test_robots_dir):
    """A second j1 cylinder mirrored about the joint (base pin at x = -0.3 m): it retracts
    where cylinder1 extends, so one pressure pair would make them fight."""
    text = (test_robots_dir / "planar3_twin.urdf").read_text()
    start = text.index('  <hydftc:actuator name="cylinder1"')
    member = text[start:text.index("</hydftc:actuator>", start) + len("</hydftc:actuator>\n")]
    mirrored = (member.replace('name="cylinder1" joint="j1" type="cylinder"',
                               'name="cylinder1b" joint="j1" type="cylinder" valve="valve1"')
                .replace('base="cyl1_base"', 'base="cyl1b_base"'))
    mirrored = "\n".join(line for line in mirrored.split("\n") if "<hydftc:valve " not in line)
    frame = ('  <joint name="cyl1b_base_joint" type="fixed">\n    <parent link="base"/>\n'
             '    <child link="cyl1b_base"/>\n    <origin xyz="-0.3 0 -0.05" rpy="0 0 0"/>\n'
             '  </joint>\n  <link name="cyl1b_base"/>\n')
    text = text.replace(member, member.replace('type="cylinder">', 'type="cylinder" '
                                               'valve="valve1">', 1) + mirrored, 1)
    anchor = '  <joint name="cyl1_base_joint"'
    text = text.replace(anchor, frame + anchor)
    path = tmp_path / "planar3_twin.urdf"
    path.write_text(text)
    with pytest.raises(ModelError, match=r"planar3_twin.urdf: <hydftc:actuator> 'cylinder1b': "
                       r"attribute 'valve' = 'valve1' joins 'cylinder1', whose lever arm on joint "
                       r"'j1' has the other sign \(-?\d.*at mid-range\); allowed: members of one "
                       r"valve group that extend together"):
        load_robot(path)
