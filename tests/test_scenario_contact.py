"""The contact laws (`hydftc.scenario.contact`) against their closed forms, and their config."""

import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.scenario.contact import (
    STANDARD_GRAVITY,
    check_contact_frames,
    contact_force,
    contact_kinds,
    make_contacts,
)

LAW = getattr(contact_force, "py_func", contact_force)  # the law's Python body
TOL = 1e-12  # relative, closed forms of a few operations


def entry(kind="plane", **fields):
    """A resolved `[[contact]]` entry: its kind's defaults, then `fields`."""
    base = {k: f.default for k, f in contact_kinds.schema(kind).items() if f.default is not None}
    return {**base, "kind": kind, "frame": "foot", **fields}


def force_of(contacts, position, point_velocity):
    """The law's force (3,) [N] for a point at `position` moving at `point_velocity`."""
    out = np.zeros(3)
    LAW(contacts, 0, np.asarray(position, float), np.eye(3), np.asarray(point_velocity, float),
        out)  # J_p = I: v is the point's velocity
    return out


def contacts_of(*entries):
    k = len(entries)
    return make_contacts(list(entries), np.zeros(k, dtype=np.int64), np.zeros(k, dtype=np.int64))


def test_no_force_above_the_plane_and_spring_force_below():
    plane = contacts_of(entry(stiffness=2.0e5, damping=0.0, point=[0.0, 0.0, 0.1]))
    assert np.array_equal(force_of(plane, [0.3, 0.0, 0.1001], [0.5, 0.0, -1.0]), np.zeros(3))
    depth = 0.004  # [m]
    force = force_of(plane, [0.3, 0.0, 0.1 - depth], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(force, [0.0, 0.0, 2.0e5 * depth], rtol=TOL)


def test_hunt_crossley_damping_and_no_pull():
    k, alpha, depth = 1.0e5, 2.0, 0.003
    plane = contacts_of(entry(stiffness=k, damping=alpha, friction=0.0))
    pressing = force_of(plane, [0, 0, -depth], [0, 0, -0.1])  # moving in: d_dot = 0.1
    np.testing.assert_allclose(pressing[2], k * depth * (1 + alpha * 0.1), rtol=TOL)
    leaving = force_of(plane, [0, 0, -depth], [0, 0, 1.0])  # 1 - alpha * 1 < 0: would pull
    assert leaving[2] == 0.0


def test_friction_regularisation_limits():
    """|v_t| >> v_s: Coulomb mu F_n against the slip; |v_t| << v_s: viscous mu F_n v_t / v_s."""
    mu, v_s, k, depth = 0.6, 0.01, 1.0e5, 0.002
    plane = contacts_of(entry(stiffness=k, damping=0.0, friction=mu, slip_velocity=v_s))
    normal = k * depth
    fast = force_of(plane, [0, 0, -depth], [10.0, 0.0, 0.0])  # 1000 v_s
    np.testing.assert_allclose(fast[0], -mu * normal, rtol=1e-6)  # 1 - 1/sqrt(1 + 1e-6)
    slow = force_of(plane, [0, 0, -depth], [1e-6, 0.0, 0.0])
    np.testing.assert_allclose(slow[0], -mu * normal * 1e-6 / v_s, rtol=1e-8)
    direction = force_of(plane, [0, 0, -depth], [3.0, 4.0, 0.0])
    np.testing.assert_allclose(direction[:2] / np.linalg.norm(direction[:2]), [-0.6, -0.8],
                               rtol=1e-12)
    assert np.linalg.norm(direction[:2]) < mu * normal  # never above the Coulomb cone


def test_tilted_plane_normal_force_along_its_normal():
    normal = np.array([0.0, 0.6, 0.8])
    plane = contacts_of(entry(stiffness=1.0e4, damping=0.0, normal=[0.0, 3.0, 4.0]))  # scaled
    force = force_of(plane, -0.01 * normal, np.zeros(3))
    np.testing.assert_allclose(force, 1.0e4 * 0.01 * normal, rtol=TOL)


def test_soil_resistance_closed_form():
    """F_s = w (gamma d^2 N_gamma + c d N_c + rho v^2 d N_a), against the velocity."""
    soil = dict(width=0.8, density=1700.0, cohesion=4.0e3, weight_factor=4.0,
                cohesion_factor=6.0, inertia_factor=1.5, slip_velocity=1e-3)
    contacts = contacts_of(entry("soil", stiffness=1.0e6, damping=0.0, **soil))
    depth, speed = 0.15, 0.5
    force = force_of(contacts, [0, 0, -depth], [-speed, 0.0, 0.0])
    gamma = 1700.0 * STANDARD_GRAVITY
    resistance = 0.8 * (gamma * depth**2 * 4.0 + 4.0e3 * depth * 6.0
                        + 1700.0 * speed**2 * depth * 1.5)
    np.testing.assert_allclose(force[0], resistance * speed / np.hypot(speed, 1e-3), rtol=TOL)
    np.testing.assert_allclose(force[2], 1.0e6 * depth, rtol=TOL)
    deeper = force_of(contacts, [0, 0, -2 * depth], [-speed, 0.0, 0.0])
    faster = force_of(contacts, [0, 0, -depth], [-2 * speed, 0.0, 0.0])
    assert deeper[0] > force[0] > 0.0 and faster[0] > force[0]
    assert np.array_equal(force_of(contacts, [0, 0, 0.01], [-speed, 0, 0]), np.zeros(3))


def test_unknown_frame_is_one_line_naming_file_entry_and_frames():
    with pytest.raises(ConfigError, match=r"^leg\.toml: contact\[1\]\.frame = 'fot' is not a "
                                          r"frame of the robot; frames: base, foot; did you "
                                          r"mean 'foot'\?$"):
        check_contact_frames([entry(), entry(frame="fot")], ["base", "foot"], "leg.toml")


def test_unknown_kind_suggests_the_nearest():
    from hydftc.core.errors import RegistryError

    with pytest.raises(RegistryError, match="unknown contact kind 'sol'.*did you mean 'soil'"):
        contact_kinds.schema("sol")


def test_zero_normal_is_refused():
    with pytest.raises(ConfigError, match=r"contact\[0\]\.normal = \[0.0, 0.0, 0.0\]"):
        contacts_of(entry(normal=[0.0, 0.0, 0.0]))
