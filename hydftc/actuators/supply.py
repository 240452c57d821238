"""The supply model: a pump, a relief valve, an accumulator and the line, with Ps a plant state.

The paper's supply is ideal: a constant pressure Ps whatever the valves draw. The optional model
of one supply (`[supply]` of a scenario, docs/assumptions.md A154-A157) makes Ps a state that
sags when the valves demand more than the pump delivers:

    C(Ps) dPs/dt = eta Q_p - Q_valves - Q_relief - Q_stuck,

with Q_p = D omega the fixed-displacement pump's flow (eta the delivered fraction: 1, or less
with a worn pump), Q_valves the flows the valves draw from the supply port, the relief valve's
Q_relief = k_r max(Ps - P_crack, 0) (linear above its cracking pressure), a relief valve stuck
open passing Q_stuck = f k_r (Ps - Pr) at any pressure (f its opening), and the supply's
capacitance C = V_line / beta + C_acc: the line's oil plus a gas-charged accumulator whose gas
(pre-charge p_0 in V_a) follows p V_g^n = p_0 V_a^n, so that C_acc = V_g / (n Ps) above the
pre-charge and 0 below (the bladder then lies on its seat).
"""

from __future__ import annotations

from typing import NamedTuple

from hydftc.compiler.branchless import select
from hydftc.compiler.jit import per_sample_scalar

SUPPLY_MODELS = ("ideal", "pump")
"""The supply models of a scenario's ``supply.model``."""


class SupplyModel(NamedTuple):
    """The true plant's supply (module docstring): all valves on one supply.

    Attributes:
        enabled: Whether Ps is a plant state (the last entry of x); False: the ideal supply.
        pump_flow: The pump's flow D omega [m^3/s].
        relief_pressure: The relief valve's cracking pressure [Pa].
        relief_gain: Its flow per pressure above cracking k_r [m^3/(s Pa)].
        precharge: The accumulator's gas pre-charge pressure p_0 [Pa].
        accumulator_volume: Its gas volume at pre-charge V_a [m^3] (0: no accumulator).
        polytropic_exponent: n of its gas law p V^n = const [-].
        line_volume: The oil volume of pump, lines and valve ports V_line [m^3].
        bulk_modulus: The line oil's bulk modulus [Pa].
        return_pressure: Tank pressure the relief valve discharges to [Pa].
        initial_pressure: Ps at t = 0 [Pa].
    """

    enabled: bool
    pump_flow: float
    relief_pressure: float
    relief_gain: float
    precharge: float
    accumulator_volume: float
    polytropic_exponent: float
    line_volume: float
    bulk_modulus: float
    return_pressure: float
    initial_pressure: float


def ideal_supply() -> SupplyModel:
    """The paper's supply: constant Ps, no state (the other fields unused)."""
    return SupplyModel(False, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0)


def supply_state_count(supply: SupplyModel) -> int:
    """Entries the supply adds to the plant state: 1 with the model, 0 for the ideal supply."""
    return 1 if supply.enabled else 0


@per_sample_scalar
def accumulator_oil_volume(p: float, precharge: float, volume: float, exponent: float) -> float:
    """Oil held by a gas-charged accumulator at pressure p [m^3]: V_a (1 - (p_0 / p)^(1/n)).

    Args:
        p: Oil pressure [Pa] (> 0).
        precharge: Gas pre-charge p_0 [Pa]; below it the accumulator is empty.
        volume: Gas volume at pre-charge V_a [m^3].
        exponent: Polytropic exponent n [-].
    """
    charged = p > precharge
    ratio = precharge / select(charged, p, precharge)
    return volume * (1.0 - ratio ** (1.0 / exponent))


@per_sample_scalar
def supply_capacitance(p: float, supply: SupplyModel) -> float:
    """dV/dp of the supply's oil, V_line / beta + C_acc [m^3/Pa] (module docstring)."""
    charged = p > supply.precharge
    pressure = select(charged, p, supply.precharge)
    gas = supply.accumulator_volume * (supply.precharge / pressure) ** (
        1.0 / supply.polytropic_exponent)
    accumulator = select(charged, gas / (supply.polytropic_exponent * pressure), 0.0)
    return supply.line_volume / supply.bulk_modulus + accumulator


@per_sample_scalar
def relief_flow(p: float, cracking: float, gain: float) -> float:
    """Flow through the relief valve [m^3/s]: k_r (p - P_crack) above cracking, else 0."""
    return select(p > cracking, gain * (p - cracking), 0.0)


@per_sample_scalar
def supply_pressure_rate(
    p: float, demand: float, supply: SupplyModel, delivered: float, stuck_open: float
) -> float:
    """dPs/dt [Pa/s] of the supply at pressure p (module docstring).

    Args:
        p: Supply pressure [Pa].
        demand: Flow the valves draw from the supply port [m^3/s] (negative: pushed back).
        supply: The supply model.
        delivered: Fraction of the pump's flow delivered [-] (1; a worn pump less).
        stuck_open: Opening of a relief valve stuck open [-] (0: it works).
    """
    loss = relief_flow(p, supply.relief_pressure, supply.relief_gain)
    stuck = stuck_open * supply.relief_gain * (p - supply.return_pressure)
    net = supply.pump_flow * delivered - demand - loss - stuck
    return net / supply_capacitance(p, supply)


def steady_pressure(supply: SupplyModel, demand: float = 0.0) -> float:
    """Ps where the pump's surplus leaves through the relief valve: P_crack + (Q_p - Q) / k_r [Pa].

    The supply's operating point while the valves draw `demand` [m^3/s] < Q_p.
    """
    return float(supply.relief_pressure + (supply.pump_flow - demand) / supply.relief_gain)

