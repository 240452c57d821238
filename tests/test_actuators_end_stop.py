"""End stops: the contact law, its defaults, its annotation, and its place in the derivative."""

import math

import numpy as np
import pytest
from test_plant_kernels import generic_derivative, generic_scratch

from hydftc.actuators import actuator_arrays
from hydftc.actuators.end_stop import (
    EXTENDED,
    RETRACTED,
    default_stiffness,
    end_stop_events,
    end_stop_force,
    end_stop_parameters,
    piston_mass,
)
from hydftc.core.errors import ModelError
from hydftc.model import load_robot
from hydftc.plant import (
    build_plant,
    compile_plant,
    make_workspace,
    oracle_derivative,
    plant_derivative,
)

LOW, HIGH = 0.281, 0.361  # [m] the leg's stroke
K, D = 4.0e6, 1.0e3  # [N/m], [N s/m]


# --------------------------------------------------------------------------- the law
def test_force_is_exactly_zero_inside_the_stroke():
    rng = np.random.default_rng(3)
    for c, c_dot in zip(rng.uniform(LOW, HIGH, 500), rng.uniform(-5.0, 5.0, 500), strict=True):
        force = end_stop_force(c, c_dot, LOW, HIGH, K, D)
        assert force == 0.0 and not math.copysign(1.0, force) < 0  # +0.0: x + 0.0 is x
    assert end_stop_force(LOW, -1.0, LOW, HIGH, K, D) == 0.0  # at the end: touching only
    assert end_stop_force(HIGH, 1.0, LOW, HIGH, K, D) == 0.0


def test_force_pushes_back_from_each_end():
    depth = 1e-4  # [m]
    assert end_stop_force(HIGH + depth, 0.0, LOW, HIGH, K, D) == pytest.approx(-K * depth)
    assert end_stop_force(LOW - depth, 0.0, LOW, HIGH, K, D) == pytest.approx(K * depth)
    # moving further in: spring plus damper
    assert end_stop_force(HIGH + depth, 0.2, LOW, HIGH, K, D) == pytest.approx(
        -(K * depth + D * 0.2), rel=1e-9)
    assert end_stop_force(LOW - depth, -0.2, LOW, HIGH, K, D) == pytest.approx(
        K * depth + D * 0.2, rel=1e-9)


def test_force_never_pulls_when_leaving_fast():
    depth = 1e-5  # [m] D * 1 m/s = 1e3 N > K * depth = 40 N
    assert end_stop_force(HIGH + depth, -1.0, LOW, HIGH, K, D) == 0.0
    assert end_stop_force(LOW - depth, 1.0, LOW, HIGH, K, D) == 0.0
    # leaving slowly: the spring still wins, the damper reduces it
    assert end_stop_force(HIGH + depth, -0.01, LOW, HIGH, K, D) == pytest.approx(
        -(K * depth - D * 0.01), rel=1e-9)


# --------------------------------------------------------------------------- defaults
def test_leg_defaults_come_from_the_stroke_and_the_piston_mass(leg):
    hip = leg.valve_actuators[0]
    assert hip.end_stop_stiffness is None and hip.end_stop_damping is None  # not annotated
    mass = 7850.0 * (math.pi * 0.016**2 / 4 * 0.016 + math.pi * 0.010**2 / 4 * 0.080)
    assert piston_mass(hip) == pytest.approx(mass, rel=1e-9)
    assert piston_mass(hip) == pytest.approx(0.0746, abs=1e-4)
    stiffness = 16e6 * hip.area_cap / (0.01 * 0.080)  # Ps A1 balanced at 0.8 mm
    assert default_stiffness(hip) == pytest.approx(stiffness, rel=1e-9)
    assert stiffness == pytest.approx(4.02e6, rel=1e-3)
    k, d = end_stop_parameters(hip)
    assert d == pytest.approx(2.0 * math.sqrt(k * mass), rel=1e-9)
    # the lightest body on that spring stays well inside RK4's stability limit at h = 50 us
    assert math.sqrt(k / mass) * 5e-5 < 0.4


def test_arrays_carry_the_stroke_ends_in_plant_coordinates(leg, planar3_rotary):
    act = actuator_arrays(leg)
    np.testing.assert_array_equal(act.stroke_min, [0.281, 0.281])
    np.testing.assert_allclose(act.stroke_max, [0.361, 0.361], rtol=0, atol=1e-15)
    rotary = actuator_arrays(planar3_rotary)
    assert rotary.stroke_min[2] == planar3_rotary.q_min[2]  # c = q for a rotary actuator
    assert rotary.stroke_max[2] == planar3_rotary.q_max[2]
    assert rotary.end_stop_damping[2] == 0.0  # no piston: a pure spring by default
    assert rotary.end_stop_stiffness[2] == pytest.approx(
        default_stiffness(planar3_rotary.valve_actuators[2]), rel=1e-15)


# --------------------------------------------------------------------------- annotation
def annotated(tmp_path, robots_dir, element):
    text = (robots_dir / "hyq_leg.urdf").read_text()
    anchor = '<hydftc:friction viscous="50" coulomb="5"/>'
    assert anchor in text
    path = tmp_path / "hyq_leg.urdf"
    path.write_text(text.replace(anchor, anchor + element, 1))  # the hip actuator
    return path


def test_annotation_sets_the_end_stop(tmp_path, robots_dir):
    robot = load_robot(annotated(tmp_path, robots_dir,
                                 '<hydftc:end_stop stiffness="1.5e6" damping="20"/>'))
    act = actuator_arrays(robot)
    assert (act.end_stop_stiffness[0], act.end_stop_damping[0]) == (1.5e6, 20.0)
    assert act.end_stop_stiffness[1] == pytest.approx(4.02e6, rel=1e-3)  # knee: defaults


@pytest.mark.parametrize(("element", "match"), [
    ('<hydftc:end_stop stiffness="-1" damping="20"/>',
     r"<hydftc:end_stop> of actuator 'hip_cylinder': attribute 'stiffness' = -1.0 N/m "
     r"must be >= 0"),
    ('<hydftc:end_stop stiffness="1e6"/>', r"<hydftc:end_stop>.*missing attribute 'damping'"),
    ('<hydftc:end_stop stiffness="1e6" damping="1" stiff="2"/>',
     r"unknown attribute 'stiff'.*Did you mean 'stiffness'"),
    ('<hydftc:end_stop stiffness="1e6" damping="1"/><hydftc:end_stop stiffness="1" damping="1"/>',
     r"<hydftc:end_stop> given twice"),
])
def test_bad_end_stop_annotation(tmp_path, robots_dir, element, match):
    with pytest.raises(ModelError, match=match):
        load_robot(annotated(tmp_path, robots_dir, element))


# --------------------------------------------------------------------------- derivative
def knee_beyond_extended_end(leg, depth):
    """q with the knee cylinder `depth` [m] past its extended end (found by bisection)."""
    high = leg.valve_actuators[1].retracted_length + leg.valve_actuators[1].stroke
    lo, hi = leg.q_min[1] - 0.5, leg.q_min[1]  # c2 grows as q2 shrinks
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if leg.valve_positions(np.array([-0.2, mid]))[1] > high + depth:
            lo = mid
        else:
            hi = mid
    return np.array([-0.2, lo])


def test_derivative_kernel_is_bit_identical_on_the_end_stop(leg, quiet_disturbances):
    description = build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg))
    params = compile_plant(description)
    rb, positions, jacobians, generic_work = generic_scratch(description)
    work = make_workspace(params)
    rng = np.random.default_rng(17)
    expected, actual = np.zeros(8), np.zeros(8)
    for depth in (1e-5, 1e-4, 1e-3):
        q = knee_beyond_extended_end(leg, depth)
        x = np.concatenate([q, rng.uniform(-2.0, 2.0, 2), [8e6, 7e6, 6e6, 5e6]])
        u = rng.uniform(-12.0, 12.0, 2)
        generic_derivative(description, rb, positions, jacobians, generic_work, 0.0, x, u, expected)
        plant_derivative(params, work, 0.0, x, u, actual)
        assert np.array_equal(actual, expected)
        # and the Pinocchio oracle agrees on the contact force's effect
        reference = oracle_derivative(leg, params, make_workspace(params), 0.0, x, u)
        np.testing.assert_allclose(actual, reference, rtol=1e-9, atol=1e-6)


def test_end_stop_adds_exactly_its_force_through_the_jacobian(leg, quiet_disturbances):
    with_stops = compile_plant(build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg)))
    act = actuator_arrays(leg)
    without = compile_plant(build_plant(leg, act._replace(end_stop_stiffness=np.zeros(2),
                                            end_stop_damping=np.zeros(2)),
                          quiet_disturbances(leg)))
    depth = 5e-4  # [m]
    q = knee_beyond_extended_end(leg, depth)
    x = np.concatenate([q, [0.0, 0.0], [8e6, 7e6, 6e6, 5e6]])  # at rest: spring only
    u = np.zeros(2)
    a, b = np.zeros(8), np.zeros(8)
    plant_derivative(with_stops, make_workspace(with_stops), 0.0, x, u, a)
    plant_derivative(without, make_workspace(without), 0.0, x, u, b)
    c = leg.valve_positions(q)[1]
    force = -act.end_stop_stiffness[1] * (c - act.stroke_max[1])  # [N], pushing back in
    assert force == pytest.approx(-act.end_stop_stiffness[1] * depth, rel=1e-6)
    extra = np.linalg.solve(leg.mass_matrix(q), leg.valve_jacobian(q)[1] * force)
    np.testing.assert_allclose(a[2:4] - b[2:4], extra, rtol=1e-6)
    np.testing.assert_array_equal(a[4:], b[4:])  # pressures: unaffected


def test_inside_the_stroke_the_end_stops_change_no_bit(leg, quiet_disturbances):
    act = actuator_arrays(leg)
    with_stops = compile_plant(build_plant(leg, act, quiet_disturbances(leg)))
    without = compile_plant(build_plant(leg, act._replace(end_stop_stiffness=np.zeros(2),
                                            end_stop_damping=np.zeros(2)),
                          quiet_disturbances(leg)))
    rng = np.random.default_rng(23)
    a, b = np.zeros(8), np.zeros(8)
    for _ in range(200):
        x = np.concatenate([rng.uniform(leg.q_min, leg.q_max), rng.uniform(-5, 5, 2),
                            rng.uniform(3e5, 16e6, 4)])
        u = rng.uniform(-12.0, 12.0, 2)
        plant_derivative(with_stops, make_workspace(with_stops), 0.0, x, u, a)
        plant_derivative(without, make_workspace(without), 0.0, x, u, b)
        assert np.array_equal(a, b)


# --------------------------------------------------------------------------- events
def test_events_from_recorded_lengths():
    time = np.arange(8) * 1e-3  # (R,) [s]
    length = np.array([[0.30, 0.3605], [0.30, 0.3612], [0.30, 0.3615], [0.30, 0.3609],
                       [0.2805, 0.35], [0.2808, 0.3611], [0.30, 0.35], [0.30, 0.35]])  # (R, 2)
    events = end_stop_events(("hip", "knee"), time, length, np.full(2, 0.281),
                             np.full(2, 0.361))
    assert [(e.actuator, e.end) for e in events] == [
        ("knee", EXTENDED), ("hip", RETRACTED), ("knee", EXTENDED)]
    first, hip, last = events
    assert (first.time, first.duration) == (1e-3, pytest.approx(1e-3))
    assert first.penetration == pytest.approx(0.5e-3, rel=1e-9)
    assert (hip.time, hip.duration, hip.penetration) == (
        4e-3, pytest.approx(1e-3), pytest.approx(0.5e-3, rel=1e-9))
    assert (last.time, last.duration) == (5e-3, 0.0)
    assert end_stop_events(("hip", "knee"), time, np.full((8, 2), 0.32), np.full(2, 0.281),
                           np.full(2, 0.361)) == ()
