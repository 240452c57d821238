"""Valve dynamics of the true plant: an optional second-order spool and a command deadband.

The paper's valve is ideal (the spool follows the command instantly, x_v = k_u u). Real servo
and proportional valves have a bandwidth; the usual model (e.g. IIT's for HyQ's Moog E024) is a
second-order spool,

    x_s'' + 2 zeta w_n x_s' + w_n^2 x_s = w_n^2 u,     x_v = k_u x_s,

with x_s the spool position in command units [V]. Its two states per valve are appended to the
plant state, x = [q, v, P1, P2, x_s, x_s'] (6n,), only when the model is switched on; the ideal
valve keeps the 4n-state plant and its generated kernels unchanged. An overlapped (or a
proportional) valve's spool passes no flow within its deadband: the command the orifices see is
u - d above d, u + d below -d and 0 between (written with `select`, branch-free). Both act in
the true plant only: the controller's model is the paper's static valve unless
``controller.valve_model = "lag"`` (`hydftc.controllers.spool`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.compiler.branchless import select
from hydftc.compiler.jit import per_sample_inline, per_sample_scalar

VALVE_MODELS = ("ideal", "second_order")
"""The valve models of the configuration's ``valve.model``."""

CONTROLLER_VALVE_MODELS = ("static", "lag")
"""The valve models the controller may assume (``controller.valve_model``,
`hydftc.controllers.spool`): the paper's static valve, or a first-order spool lag."""

DEFAULT_NATURAL_FREQUENCY = 1600.0
"""Spool natural frequency w_n [rad/s]: IIT's second-order model of HyQ's Moog E024 servo valve
(about 250 Hz bandwidth), with DEFAULT_DAMPING_RATIO (docs/assumptions.md A73)."""

DEFAULT_DAMPING_RATIO = 0.5
"""Spool damping ratio zeta [-] of the same model."""


class ValveDynamics(NamedTuple):
    """How the true plant's valves respond to their command (module docstring).

    Attributes:
        second_order: Whether the spool states are part of the plant state.
        natural_frequency: Spool natural frequency w_n per valve (n,) [rad/s].
        damping_ratio: Spool damping ratio zeta per valve (n,) [-].
        deadband: Command deadband d per valve (n,) [V]; 0: none.
    """

    second_order: bool
    natural_frequency: np.ndarray
    damping_ratio: np.ndarray
    deadband: np.ndarray


def ideal_valves(n: int) -> ValveDynamics:
    """The paper's valves: no spool dynamics, no deadband (n valves)."""
    return ValveDynamics(False, np.full(n, DEFAULT_NATURAL_FREQUENCY),
                         np.full(n, DEFAULT_DAMPING_RATIO), np.zeros(n))  # fmt: skip


def state_size(valves: ValveDynamics, joints: int | None = None) -> int:
    """Length of the plant state: 2n + 2n_v, or 2n + 4n_v with the spool states.

    n_v is the number of valves (`valves`' length), n that of joints (None: n_v).
    """
    n_v = valves.deadband.shape[0]
    n = n_v if joints is None else joints
    return 2 * n + (4 * n_v if valves.second_order else 2 * n_v)


@per_sample_scalar
def spool_acceleration(
    u: float, position: float, rate: float, frequency: float, damping: float
) -> float:
    """x_s'' = w_n^2 (u - x_s) - 2 zeta w_n x_s' [V/s^2].

    Args:
        u: Command [V].
        position: Spool position x_s [V].
        rate: Spool rate x_s' [V/s].
        frequency: Natural frequency w_n [rad/s].
        damping: Damping ratio zeta [-].
    """
    return frequency * frequency * (u - position) - 2.0 * damping * frequency * rate


@per_sample_scalar
def deadband_command(u: float, width: float) -> float:
    """The command the orifices see through a deadband of half-width `width` [V] (branch-free)."""
    return select(u > width, u - width, select(u < -width, u + width, 0.0))


@per_sample_inline
def limited_command(act, i: int, value: float) -> float:
    """`value` clipped to valve i's command range [u_min, u_max] of `act` (ActuatorArrays) [V]."""
    return min(max(value, act.u_min[i]), act.u_max[i])
