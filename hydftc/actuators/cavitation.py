"""Cavitation: the effective bulk modulus of oil with entrained air, zero at vapour pressure.

The true plant's chambers only (docs/assumptions.md A150-A153); the controllers' models keep the
paper's constant beta_e. Pressures are absolute. The effective bulk modulus falls with pressure as
entrained air expands (an isothermal air-fraction model) and goes smoothly to zero at the vapour
pressure, so a chamber emptied against vacuum settles at the floor instead of going below it.
"""

from __future__ import annotations

from hydftc.compiler.branchless import select
from hydftc.compiler.jit import per_sample_scalar

REFERENCE_PRESSURE = 101325.0  # [Pa] atmospheric: the air fraction is given at this pressure
# Defaults of `simulation.vapour_pressure`, `cavitation_band`, `air_fraction` (A151-A152):
VAPOUR_PRESSURE = 2.0e3  # [Pa] absolute, mineral oil near 40 C: below the gas-release range
CAVITATION_BAND = 1.0e5  # [Pa] below the paper's healthy chamber pressures after start-up
AIR_FRACTION = 0.0  # [-] the paper's constant beta_e above the floor
GAS_PRESSURE_MIN = 1.0  # [Pa] the gas law's pressure never below this (no division by 0)
# [s] a pressure below the floor returns to it with this time constant (A152): a numerical
# device only (the continuous-time pressure never crosses the floor; an explicit step can), a
# fifth of it per 0.2 ms plant step, well inside RK4's and BS3's stability limits
VAPOUR_RELAXATION_TIME = 1.0e-3


@per_sample_scalar
def effective_bulk_modulus(
    p: float, net_flow: float, bulk_modulus: float, vapour_pressure: float, band: float,
    air_fraction: float,
) -> float:
    """Effective bulk modulus of a chamber's oil with entrained air and its vapour floor [Pa].

    beta(p) = beta_l (1 + a) / (1 + a beta_l / p), a = alpha p_0 / p: oil of compliance
    1 / beta_l with isothermal air of volume fraction alpha at p_0 = 101325 Pa (the entrained-air
    model of the reviewed literature, docs/assumptions.md A150). While the chamber is emptied
    (net_flow < 0) it is multiplied by the floor factor g = s (2 - s), s = (p - p_v) / band
    clipped to [0, 1], which falls linearly to 0 at the vapour pressure p_v: vapour fills what
    the oil leaves, the pressure settles on the floor; any inflow recompresses at beta(p) (the
    void collapses at once, A151). g is 1 from p_v + band up, so alpha = 0 there gives beta_l
    exactly, bit for bit.

    Args:
        p: Chamber pressure, absolute [Pa].
        net_flow: Net flow into the chamber [m^3/s] (`net_chamber_flows`).
        bulk_modulus: Bulk modulus of the air-free oil beta_l [Pa].
        vapour_pressure: Vapour pressure p_v, the floor [Pa] (> 0).
        band: Width of the floor's transition [Pa] (> 0).
        air_fraction: Entrained air volume fraction alpha at p_0 [-] (>= 0).
    """
    above = p > vapour_pressure  # branch-free: traced into the plant's derivative
    pressure = select(above, p, vapour_pressure)  # the gas law's p, kept > 0 (also without
    pressure = select(pressure > GAS_PRESSURE_MIN, pressure, GAS_PRESSURE_MIN)  # a floor, A158)
    gas = air_fraction * REFERENCE_PRESSURE / pressure
    mixture = bulk_modulus * (1.0 + gas) / (1.0 + gas * bulk_modulus / pressure)
    s = (p - vapour_pressure) / band
    s = select(s < 1.0, select(above, s, 0.0), 1.0)
    return mixture * select(net_flow < 0.0, s * (2.0 - s), 1.0)


@per_sample_scalar
def cavitating_pressure_rate(
    p: float, net_flow: float, volume: float, bulk_modulus: float, vapour_pressure: float,
    band: float, air_fraction: float,
) -> float:
    """A true-plant chamber's pressure rate beta(p) / V Q_net, eq. (6) with cavitation [Pa/s].

    Below the vapour pressure (reached only by a discrete step's overshoot) it adds
    (p_v - p) / tau_v, tau_v = `VAPOUR_RELAXATION_TIME`: the oil boils off until p_v is back.

    Args:
        p: Chamber pressure, absolute [Pa].
        net_flow: Net flow into the chamber [m^3/s].
        volume: Chamber volume [m^3].
        bulk_modulus: Bulk modulus of the air-free oil [Pa].
        vapour_pressure: Vapour pressure [Pa].
        band: Width of the floor's transition [Pa].
        air_fraction: Entrained air volume fraction at 101325 Pa [-].
    """
    beta = effective_bulk_modulus(p, net_flow, bulk_modulus, vapour_pressure, band,
                                  air_fraction)
    below = select(p < vapour_pressure, vapour_pressure - p, 0.0)  # exactly 0.0 above
    return beta / volume * net_flow + below / VAPOUR_RELAXATION_TIME
