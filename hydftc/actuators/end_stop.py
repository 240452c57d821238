"""End stops: the stiff, damped contact force at each end of an actuator's stroke.

A real cylinder cannot leave its stroke [c_min, c_max]: past either end the piston meets the
cylinder's head or cap. The plant models that contact as a one-sided spring-damper on the
penetration beyond the end,

    F = k (c - c_max) + d c_dot          past the extended end (pushing back, F >= 0),
    F = k (c_min - c) - d c_dot          past the retracted end (pushing out, F >= 0),

never pulling (a contact cannot hold the piston against its end: the force is clipped at 0),
and exactly 0.0 inside the stroke, so that a run which never reaches the ends is bit-identical to
one without end stops. The force is written branch-free (`hydftc.compiler.branchless.select`),
as the plant's traced derivative requires.

Defaults (when the annotation gives no ``<hydftc:end_stop>``; docs/assumptions.md A30):

- stiffness k = Ps A1 / (PENETRATION_FRACTION stroke): the whole hydraulic force Ps A1 (the
  largest the actuator can push with) is balanced by 1 % of the stroke of penetration
  (0.8 mm on the HyQ leg's 80 mm cylinders: k = 4.0e6 N/m);
- damping d = 2 sqrt(k m_p): critical damping of the piston mass m_p on that spring. m_p is
  estimated as steel (STEEL_DENSITY) of a piston disc as long as the bore plus a rod as long as
  the stroke (0.075 kg on the HyQ leg: d = 1.1e3 N s/m). The piston is the lightest body that
  can hit the stop, so sqrt(k / m_p) = 7.3e3 rad/s bounds the contact's frequency for any load
  (RK4 at h = 50 us: omega h = 0.37, inside its stability limit 2.8).

A rotary actuator has no piston: its default damping is 0 (a pure spring at the joint range's
ends, stiffness from its displacement, Ps and range as above); give ``damping`` to change it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydftc.compiler.branchless import select
from hydftc.compiler.jit import per_sample_scalar
from hydftc.model.annotations import ActuatorSpec

PENETRATION_FRACTION = 0.01  # [-] penetration, per unit stroke, that balances the force Ps A1
STEEL_DENSITY = 7850.0  # [kg/m^3] piston and rod material (carbon steel)

EXTENDED = "extended"
RETRACTED = "retracted"


@per_sample_scalar
def end_stop_force(
    c: float, c_dot: float, low: float, high: float, stiffness: float, damping: float
) -> float:
    """Contact force of the end stops along the actuator's extension [N] (rotary: [N m]).

    Positive extends the actuator. Exactly 0.0 for low <= c <= high.

    Args:
        c: Actuator coordinate [m] (rotary: [rad]).
        c_dot: Its rate [m/s] (rotary: [rad/s]).
        low: Retracted end of the stroke c_min [m].
        high: Extended end of the stroke c_max [m].
        stiffness: Contact stiffness k [N/m] (rotary: [N m/rad]).
        damping: Contact damping d [N s/m] (rotary: [N m s/rad]).
    """
    beyond = c - high  # > 0: past the extended end
    below = low - c  # > 0: past the retracted end
    push_in = stiffness * beyond + damping * c_dot
    push_out = stiffness * below - damping * c_dot
    at_high = select(beyond > 0.0, select(push_in > 0.0, push_in, 0.0), 0.0)
    at_low = select(below > 0.0, select(push_out > 0.0, push_out, 0.0), 0.0)
    return at_low - at_high


@per_sample_scalar
def penetration(c: float, low: float, high: float) -> float:
    """How far c is beyond the nearer end of [low, high] [m] (rotary: [rad]); <= 0 inside."""
    return max(c - high, low - c)


def piston_mass(spec: ActuatorSpec) -> float:
    """Estimated moving mass of a cylinder's piston and rod [kg] (0 for a rotary actuator).

    Steel piston disc of length = bore, rod of length = stroke (module docstring).
    """
    if spec.kind != "cylinder" or spec.rod is None or spec.bore is None:  # both set on one
        return 0.0
    rod_area = math.pi * spec.rod**2 / 4.0  # [m^2]
    return STEEL_DENSITY * (spec.area_cap * spec.bore + rod_area * spec.stroke)


def default_stiffness(spec: ActuatorSpec) -> float:
    """Default stiffness Ps A1 / (PENETRATION_FRACTION stroke) [N/m] (rotary: [N m/rad])."""
    return spec.supply_pressure * spec.area_cap / (PENETRATION_FRACTION * spec.stroke)


def end_stop_parameters(spec: ActuatorSpec) -> tuple[float, float]:
    """(stiffness, damping) of the actuator's end stops: the annotation's, else the defaults.

    A motor on a continuous joint (infinite stroke) has none: (0, 0).
    """
    if math.isinf(spec.stroke):
        return 0.0, 0.0
    stiffness = spec.end_stop_stiffness
    if stiffness is None:
        stiffness = default_stiffness(spec)
    damping = spec.end_stop_damping
    if damping is None:
        damping = 2.0 * math.sqrt(stiffness * piston_mass(spec))
    return stiffness, damping


class EndStopEvent(NamedTuple):
    """One contact of an actuator with an end of its stroke, found in recorded lengths.

    Attributes:
        actuator: Actuator name.
        end: "extended" or "retracted".
        time: First recorded time in contact [s].
        duration: Recorded time in contact, first to last row in contact [s].
        penetration: Largest recorded penetration beyond the end [m] (rotary: [rad]).
    """

    actuator: str
    end: str
    time: float
    duration: float
    penetration: float

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return self._asdict()


def end_stop_events(
    names: tuple[str, ...], time: np.ndarray, length: np.ndarray, low: np.ndarray,
    high: np.ndarray,
) -> tuple[EndStopEvent, ...]:
    """Every contact with a stroke end in recorded actuator lengths, in time order.

    A contact is a run of consecutive rows beyond one end; its timing and penetration are those
    of the recorded rows (a contact between two rows is not seen).

    Args:
        names: Actuator names (n,).
        time: Record times (R,) [s].
        length: Actuator coordinates at those times (R, n) [m] (rotary: [rad]).
        low: Retracted ends (n,) [m].
        high: Extended ends (n,) [m].
    """
    events = []
    for i, name in enumerate(names):
        for end, depth in ((EXTENDED, length[:, i] - high[i]), (RETRACTED, low[i] - length[:, i])):
            inside = np.concatenate([[False], depth > 0.0, [False]])  # (R + 2,)
            edges = np.flatnonzero(inside[1:] != inside[:-1])  # starts and stops, alternating
            for first, stop in zip(edges[::2], edges[1::2], strict=True):
                events.append(EndStopEvent(
                    name, end, float(time[first]), float(time[stop - 1] - time[first]),
                    float(depth[first:stop].max()),
                ))
    return tuple(sorted(events, key=lambda e: e.time))
