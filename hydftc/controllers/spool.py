"""The controller's model of its valves' spools (``controller.valve_model``).

``"static"`` (default) is the paper's valve: the orifices see the command u at once. ``"lag"``
models each spool as the first-order lag

    tau dx_s/dt = u - x_s,    tau = 2 zeta / w_n [s],

the low-frequency approximation of the true plant's second-order spool (`hydftc.actuators.valve`:
same static gain and same first moment, i.e. the same delay at low frequency), with w_n and zeta
of the scenario's ``[valve]`` section. The law's u of eq. (32) then becomes the desired spool
position x_s*, and three things follow for a command held over the period T:

- the spool estimate x_s_hat is the lag's zero-order-hold discretisation,
  x_s_hat <- a x_s_hat + (1 - a) u with a = exp(-T / tau), driven by the held u (an open-loop
  model: no spool position is measured, Assumption 2);
- the command is the lag's exact discrete inverse, the first-order lead
  u = sat(x_s* + tau_d (x_s* - x_s_hat) / T), tau_d = a T / (1 - a) = tau - T / 2 + O(T^2 / tau),
  which brings the model's spool to x_s* at the end of the sample (deadbeat): while it tracks,
  x_s_hat is the previous x_s*, so this is u = x_s* + tau dx_s*/dt with the derivative of the
  sampled x_s* (docs/assumptions.md A84);
- the matched observer (21) and the leakage identifier (24) see, in place of u, the spool
  estimate the held u reaches at the end of the sample: x_s* itself while the lead is not
  saturated, less when it is. The law (32) assumes the force rate follows x_s*; what the spool
  does differently within the sample (the deadbeat's approach from the previous x_s*, the true
  spool's second order) is left to the matched observer, a disturbance observer, to absorb as
  it absorbs every other model error (docs/assumptions.md A85: feeding it the spool's mean over
  the sample instead made the healthy tracking error worse).

With tau = 0 (every valve of ``"static"``) a = tau_d = 0 and `select` picks u itself, so the
command and the estimators' inputs are bit-identical to the static valve's and the compiled
loop keeps one signature (the arrays are runtime data).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydftc.actuators.valve import CONTROLLER_VALVE_MODELS, ValveDynamics
from hydftc.compiler.branchless import select
from hydftc.compiler.jit import per_sample_inline
from hydftc.core.errors import ConfigError


class SpoolModel(NamedTuple):
    """The controller's first-order spool per valve, discretised for the period T.

    Attributes:
        time_constant: tau per valve (n,) [s]; 0: the static valve.
        decay: a = exp(-T / tau) per valve (n,) [-]; 0 where tau = 0.
        lead_gain: a / (1 - a) = tau_d / T per valve (n,) [-]; 0 where tau = 0.
    """

    time_constant: np.ndarray  # (n,)
    decay: np.ndarray  # (n,)
    lead_gain: np.ndarray  # (n,)


def spool_time_constants(valves: ValveDynamics) -> np.ndarray:
    """The time constant tau = 2 zeta / w_n per valve (n,) [s] of a second-order spool."""
    return 2.0 * valves.damping_ratio / valves.natural_frequency


def make_spool_model(model: str, valves: ValveDynamics, period: float) -> SpoolModel:
    """The controller's spool model for ``controller.valve_model = model``.

    Args:
        model: "static" or "lag".
        valves: The scenario's `[valve]` section (the controller's nominal spool).
        period: Controller period T [s].

    Raises:
        ConfigError: If `model` is not one of `CONTROLLER_VALVE_MODELS`.
    """
    if model not in CONTROLLER_VALVE_MODELS:
        raise ConfigError(
            f"controller.valve_model = {model!r} is not allowed; one of "
            + ", ".join(repr(m) for m in CONTROLLER_VALVE_MODELS)
        )
    n = valves.natural_frequency.shape[0]
    if model == "static":
        return SpoolModel(np.zeros(n), np.zeros(n), np.zeros(n))
    tau = spool_time_constants(valves)  # (n,) [s], > 0: the schema's ranges
    ratio = period / tau  # (n,) T / tau [-]
    return SpoolModel(tau, np.exp(-ratio), 1.0 / np.expm1(ratio))


@per_sample_inline
def spool_command(spool: SpoolModel, i: int, target: float, estimate: float) -> float:
    """The lead: the command that brings valve i's model spool from `estimate` to `target` [V].

    Args:
        spool: The controller's spool model.
        i: Valve index.
        target: Desired spool position x_s* (the law's eq. 32) [V].
        estimate: Spool estimate x_s_hat at this sample [V].
    """
    lead = target + spool.lead_gain[i] * (target - estimate)
    return select(spool.time_constant[i] > 0.0, lead, target)


@per_sample_inline
def spool_seen(spool: SpoolModel, i: int, u: float, reached: float) -> float:
    """What valve i's orifices see for the estimators: u, or the spool the held u reaches [V].

    Args:
        spool: The controller's spool model.
        i: Valve index.
        u: The held command [V].
        reached: The spool estimate at the end of the sample (`spool_advance`) [V].
    """
    return select(spool.time_constant[i] > 0.0, reached, u)


@per_sample_inline
def spool_advance(spool: SpoolModel, i: int, u: float, estimate: float) -> float:
    """Valve i's spool estimate one period later with u held (exact ZOH step) [V]."""
    return u + (estimate - u) * spool.decay[i]
