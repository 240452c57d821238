"""The supply model: pump, relief valve, accumulator and line, against their closed forms."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydftc.actuators.supply import (
    SupplyModel,
    accumulator_oil_volume,
    relief_flow,
    steady_pressure,
    supply_capacitance,
    supply_pressure_rate,
)

BETA = 1.25e9  # line oil [Pa]


def pump_supply(**changes) -> SupplyModel:
    """A HyQ-sized supply: 10 L/min at 16 MPa cracking, a 0.16 L accumulator at 8 MPa."""
    values = dict(
        enabled=True, pump_flow=10e-3 / 60.0, relief_pressure=16e6, relief_gain=1e-10,
        precharge=8e6, accumulator_volume=0.16e-3, polytropic_exponent=1.4,
        line_volume=0.2e-3, bulk_modulus=BETA, return_pressure=3e5, initial_pressure=16e6,
    )
    return SupplyModel(**{**values, **changes})


@pytest.mark.parametrize("exponent", [1.0, 1.4])
def test_accumulator_gas_follows_the_polytropic_law(exponent):
    """p V_g^n = p_0 V_a^n, V_g = V_a - V_oil; empty below the pre-charge."""
    p0, va = 8e6, 0.16e-3
    for p in np.linspace(8.5e6, 30e6, 12):
        gas = va - accumulator_oil_volume(p, p0, va, exponent)
        assert p * gas**exponent == pytest.approx(p0 * va**exponent, rel=1e-12)
    assert accumulator_oil_volume(5e6, p0, va, exponent) == 0.0


def test_capacitance_is_the_derivative_of_the_stored_volume():
    supply = pump_supply()
    for p in np.linspace(9e6, 20e6, 7):
        h = 1.0  # [Pa]
        stored = [accumulator_oil_volume(p + s, supply.precharge, supply.accumulator_volume,
                                         supply.polytropic_exponent) + supply.line_volume
                  * (p + s) / BETA for s in (-h, h)]
        assert supply_capacitance(p, supply) == pytest.approx((stored[1] - stored[0]) / (2 * h),
                                                              rel=1e-6)
    # below the pre-charge only the line's oil
    assert supply_capacitance(5e6, supply) == supply.line_volume / BETA


def test_relief_valve_opens_at_its_cracking_pressure():
    assert relief_flow(16e6 - 1.0, 16e6, 1e-10) == 0.0
    assert relief_flow(16e6, 16e6, 1e-10) == 0.0
    assert relief_flow(16.5e6, 16e6, 1e-10) == pytest.approx(1e-10 * 0.5e6, rel=1e-15)


@pytest.mark.parametrize("demand", [0.0, 5e-5])
def test_supply_settles_where_the_relief_valve_passes_the_surplus(demand):
    """P_crack + (Q_p - Q) / k_r: from below, the pump charges the accumulator up to it."""
    supply = pump_supply()

    def rate(t, y):
        return [supply_pressure_rate(y[0], demand, supply, 1.0, 0.0)]

    sol = solve_ivp(rate, (0.0, 30.0), [10e6], method="LSODA", rtol=1e-10, atol=1.0)
    expected = steady_pressure(supply, demand)
    assert expected == pytest.approx(16e6 + (supply.pump_flow - demand) / 1e-10)
    assert sol.y[0, -1] == pytest.approx(expected, rel=1e-7)


def test_demand_above_the_pump_flow_drains_the_accumulator_by_the_polytropic_law():
    """With the pump short of the demand by dQ for T seconds, the supply delivers dQ T from its
    accumulator and line: V_oil(p_a) - V_oil(p_b) + V_line (p_a - p_b) / beta = dQ T."""
    supply = pump_supply()
    shortfall, duration = 2e-5, 2.0  # [m^3/s], [s]: 40 mL out of a 0.16 L accumulator
    demand = supply.pump_flow + shortfall
    pa = 15e6  # below cracking: the relief valve stays shut

    def rate(t, y):
        return [supply_pressure_rate(y[0], demand, supply, 1.0, 0.0)]

    sol = solve_ivp(rate, (0.0, duration), [pa], rtol=1e-11, atol=1e-3)
    pb = sol.y[0, -1]
    assert supply.precharge < pb < pa  # sagged, the accumulator still charged

    def stored(p):
        return (accumulator_oil_volume(p, supply.precharge, supply.accumulator_volume,
                                       supply.polytropic_exponent) + supply.line_volume * p / BETA)

    assert stored(pa) - stored(pb) == pytest.approx(shortfall * duration, rel=1e-7)


def test_worn_pump_and_stuck_relief_lower_the_steady_pressure():
    """Closed forms: a pump delivering eta Q_p settles at P_crack + eta Q_p / k_r; a relief
    valve stuck open at f, with no flow through the relief, at Pr + Q_p / (f k_r)."""
    supply = pump_supply(relief_gain=2e-11, pump_flow=1e-4)
    eta = 0.6

    def settle(delivered, stuck):
        sol = solve_ivp(lambda t, y: [supply_pressure_rate(y[0], 0.0, supply, delivered, stuck)],
                        (0.0, 60.0), [12e6], method="LSODA", rtol=1e-10, atol=1.0)
        return sol.y[0, -1]

    assert settle(eta, 0.0) == pytest.approx(16e6 + eta * 1e-4 / 2e-11, rel=1e-7)
    stuck = 1.0  # [-] fully open: Pr + Q_p / k_r = 5.3 MPa, below cracking
    p = settle(1.0, stuck)
    assert p == pytest.approx(supply.return_pressure + 1e-4 / (stuck * 2e-11), rel=1e-7)
    assert p < supply.relief_pressure
    assert math.isfinite(p)
