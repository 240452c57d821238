"""The contact forces of a plant along a recorded trajectory (what a record holds of them).

A compliant contact's force is a function of the state (q, v) alone
(`hydftc.scenario.contact`), so it is evaluated after a run at the recorded rows, with the
plant's own kinematics kernel and force law: the force the plant felt there, to the bit.
"""

from __future__ import annotations

import numpy as np

from hydftc.compiler.jit import compiled
from hydftc.plant.dynamics import plant_kinematics
from hydftc.plant.parameters import PlantParams, PlantWorkspace, make_workspace
from hydftc.scenario.contact import contact_count, contact_force


def recorded_contact_forces(
    plant: PlantParams, position: np.ndarray, velocity: np.ndarray
) -> np.ndarray:
    """World-frame force of every contact at each row (R, 3 k) [N]; NaN rows stay NaN.

    Args:
        plant: The compiled true plant.
        position: Joint positions q (R, n) [rad].
        velocity: Joint velocities v (R, n) [rad/s].
    """
    rows, k = position.shape[0], contact_count(plant.contacts)
    out = np.full((rows, 3 * k), np.nan)
    if k == 0 or rows == 0:
        return out
    _contact_forces_along(plant, make_workspace(plant), np.ascontiguousarray(position),
                          np.ascontiguousarray(velocity), out)
    return out


@compiled
def _contact_forces_along(
    plant: PlantParams, work: PlantWorkspace, position: np.ndarray, velocity: np.ndarray,
    out: np.ndarray,
) -> None:
    """`recorded_contact_forces` row by row into out (R, 3 k) (rows with a NaN skipped)."""
    n = position.shape[1]
    q, v = np.zeros(n), np.zeros(n)
    contacts = plant.contacts
    for r in range(position.shape[0]):
        if np.isnan(position[r]).any() or np.isnan(velocity[r]).any():
            continue
        q[:] = position[r]
        v[:] = velocity[r]
        plant_kinematics(plant, work, q, v)
        for c in range(contacts.kind.shape[0]):
            force = work.contact_force[c]
            contact_force(contacts, c, work.contact_position[c], work.contact_jacobian[c], v,
                          force)
            for axis in range(3):
                out[r, 3 * c + axis] = force[axis]
