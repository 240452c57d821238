"""Disturbances and faults acting on the plant, as compiled-friendly arrays.

- Friction (mismatched): joint viscous + Coulomb (from the URDF `<dynamics>`), cylinder viscous +
  Coulomb (from the hydraulic annotation), Coulomb smoothed with tanh (Assumption 1, eqs. 2-3).
- External end-effector force F_d(t) = force * profile(t) in the world frame [N].
- Matched disturbance: f_i(t) = sum_k a_ik sin(2 pi t / T_k + phi_k); it enters the chamber
  pressure rates as w1_i = to_p1_i f_i(t), w2_i = to_p2_i f_i(t) (eq. 6). The two coefficients
  encode the interpretation chosen in the config (see `matched_coupling`).
- Faults: the parsed `[[faults]]` as a `hydftc.faults.FaultTable`, evaluated by
  `hydftc.faults.table` (plant channels in the derivative's time terms, sensor channels in the
  measurement).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.core.errors import ConfigError
from hydftc.scenario.profiles import profile_value

if TYPE_CHECKING:  # hydftc.faults builds on the scenario's profiles
    from hydftc.faults.table import FaultTable

MATCHED_INTERPRETATIONS = ("pressure_rate", "force_rate")


class Disturbances(NamedTuple):
    """Everything that acts on the true plant besides the valve command.

    Attributes:
        joint_viscous: Joint viscous friction B_v (n,) [N m s/rad].
        joint_coulomb: Joint Coulomb friction B_C (n,) [N m].
        joint_velocity_scale: tanh velocity scale of joint Coulomb friction [rad/s].
        actuator_viscous: Cylinder viscous friction D_v, one per cylinder (n_a,) [N s/m].
        actuator_coulomb: Cylinder Coulomb friction D_C, one per cylinder (n_a,) [N].
        actuator_velocity_scale: tanh velocity scale of cylinder Coulomb friction [m/s].
        force: External end-effector force amplitude (3,) in the world frame [N].
        force_kind: Profile kind of the external force.
        force_onset: Onset of the external force [s].
        force_rate: Rate of the external-force profile [1/s].
        matched_amplitude: Sinusoid amplitudes a_ik (n, K) [Pa/s or N/s, see coupling].
        matched_omega: Sinusoid angular frequencies 2 pi / T_k (K,) [rad/s].
        matched_phase: Sinusoid phases (K,) [rad].
        matched_to_p1: Coefficient from f_i to w1_i (n,).
        matched_to_p2: Coefficient from f_i to w2_i (n,).
        faults: The scenario's faults, one row per effect (`hydftc.faults.FaultTable`).
    """

    joint_viscous: np.ndarray
    joint_coulomb: np.ndarray
    joint_velocity_scale: float
    actuator_viscous: np.ndarray
    actuator_coulomb: np.ndarray
    actuator_velocity_scale: float
    force: np.ndarray
    force_kind: int
    force_onset: float
    force_rate: float
    matched_amplitude: np.ndarray
    matched_omega: np.ndarray
    matched_phase: np.ndarray
    matched_to_p1: np.ndarray
    matched_to_p2: np.ndarray
    faults: FaultTable


def matched_coupling(
    interpretation: str, area_cap: np.ndarray, area_rod: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients (to_p1, to_p2) mapping the matched disturbance f_i onto w1_i, w2_i.

    Args:
        interpretation: "pressure_rate": f_i is the pressure-rate modelling error of both
            chambers, w1 = w2 = f_i [Pa/s], so the lumped term on x3 is (A1 - A2) f_i [N/s].
            "force_rate": f_i is the lumped term on x3 itself [N/s], split equally between the
            chambers, w1 = f_i / (2 A1), w2 = -f_i / (2 A2).
        area_cap: A1 (n,) [m^2].
        area_rod: A2 (n,) [m^2].
    """
    if interpretation == "pressure_rate":
        return np.ones_like(area_cap), np.ones_like(area_rod)
    if interpretation == "force_rate":
        return 0.5 / area_cap, -0.5 / area_rod
    raise ConfigError(
        f"matched disturbance interpretation {interpretation!r} is not one of "
        f"{', '.join(MATCHED_INTERPRETATIONS)}"
    )


@per_sample
def matched_disturbances(
    dist: Disturbances, t: float, sines: np.ndarray, out: np.ndarray
) -> None:
    """Matched disturbance f_i(t) of every actuator (n,) [unit of the amplitudes] into out.

    sines (K,) is scratch: each sinusoid is evaluated once and shared by all actuators.
    """
    for k in range(dist.matched_omega.shape[0]):
        sines[k] = np.sin(dist.matched_omega[k] * t + dist.matched_phase[k])
    for i in range(out.shape[0]):
        total = 0.0
        for k in range(sines.shape[0]):
            total += dist.matched_amplitude[i, k] * sines[k]
        out[i] = total


@per_sample_inline
def external_force(dist: Disturbances, t: float, out: np.ndarray) -> None:
    """World-frame end-effector force F_d(t) (3,) [N] written into out."""
    scale = profile_value(dist.force_kind, dist.force_onset, 1.0, dist.force_rate, t)
    for k in range(3):
        out[k] = dist.force[k] * scale
