"""`diagnose_accommodate`: BC2's law with its own online diagnoser, accommodating what it isolates.

The law diagnoses for itself (the loop's diagnoser is an observer only): it holds its own copy
of the online residual bank (`hydftc.diagnosers.online_bank`) and runs it every sample on what
it measures (q, P1, P2) and the command it applied, exactly as the loop's diagnoser would.
The bank's current alarm selects one accommodation, applied from the next sample on and faded
in over FADE_TIME (docs/diagnosis.md, "Accommodation"; docs/assumptions.md A200-A205):

- a sensor fault (pressure-sensor bias or gain) becomes a *virtual sensor*: the law sees
  (y - b) / (1 + g) in place of the faulty chamber pressure y;
- a plant fault becomes a *virtual actuator*: the law computes the command u_v of the healthy
  nominal valve (its observers advance on u_v, so their model stays the nominal one), and the
  valve receives the command that makes the diagnosed faulty valve deliver u_v's force rate:
  u = u_v / k (gain loss to the factor k), u = u_v - b (valve bias b), u = u_v + f_L / f1
  (internal or external leakage: f_L the force rate the diagnosed leakage takes, on the right
  chamber or both; f1 the valve's authority), u = u_v f1(Ps) / f1(Ps - dPs) (supply drop: the
  estimated supply pressure in the valve inverse of every valve on that supply);
- a stuck position sensor (no redundant measurement of q: nothing to replace it with): a hold,
  the joint's valves faded to their null, which locks the joint hydraulically (a safe stop);
- no alarm, "unknown", another position-sensor fault or a stuck or noisy pressure sensor: no
  fault-specific compensation, the command is BC2's to the bit.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydftc.actuators.force_dynamics import leakage_regressor, stiffness
from hydftc.actuators.valve import limited_command
from hydftc.compiler.jit import per_sample, per_sample_inline
from hydftc.compiler.laws import register_law
from hydftc.controllers.backstepping import (
    BacksteppingParams,
    BacksteppingState,
    BacksteppingWork,
    advance_estimators,
    backstepping_command,
)
from hydftc.controllers.base import ControllerContext, Estimates
from hydftc.controllers.builtin import VARIANTS, BacksteppingController
from hydftc.controllers.names import BC2
from hydftc.diagnosers.alarms import (
    FAULT_TYPES,
    LOCATION,
    MAGNITUDE,
    MODE,
    MODES,
    TYPE,
    empty_alarm,
    location_names,
    type_code,
)
from hydftc.diagnosers.base import check_parameters
from hydftc.diagnosers.online_bank import (
    BankParams,
    BankState,
    online_bank,
    online_bank_step,
)
from hydftc.diagnosers.residual_bank import ResidualBank
from hydftc.faults.catalogue import CHAMBERS, supplies
from hydftc.model.robot import Robot
from hydftc.plant.parameters import PlantWorkspace

#: What the law does per diagnosed (type, mode): the accommodation codes of `accommodate`.
NONE, SENSOR_BIAS, SENSOR_GAIN, INTERNAL, EXTERNAL, SUPPLY, GAIN_LOSS, BIAS, HOLD = range(9)
#: Smallest remaining valve-gain factor the law divides by [-]: a gain loss diagnosed beyond it
#: is accommodated as this one (the command saturates well before; A202).
GAIN_FLOOR = 0.2
#: Time over which an accommodation is faded in, or out when the verdict changes [s]: 50 time
#: constants of the paper's matched observer (bandwidth 100 1/s), whose estimate x5_hat then
#: lags the disturbance the accommodation removes by about 2 % of it (A205). An abrupt switch
#: leaves x5_hat compensating what the accommodation already removes, for the observer's
#: settling time: measured peaks 1.2-1.8 times BC2's at the switch.
FADE_TIME = 0.5
#: Relative uncertainty of a diagnosed supply drop [-]: issue 22's accuracy of an isolated
#: magnitude (within 20 %). The supply correction applied is its lower bound, the ratio less
#: its change over that uncertainty: none where the estimate cannot say how much authority is
#: left (a chamber near the reduced supply; A202).
MAGNITUDE_UNCERTAINTY = 0.2
#: Largest authority ratio f1(Ps) / f1(Ps_hat) of a supply drop's correction [-] (A202).
SUPPLY_RATIO_MAX = 5.0


class AccommodationParams(NamedTuple):
    """Fixed for a run: how an alarm's codes map to the valves (L locations, n_v valves).

    Attributes:
        actions: Accommodation code per fault-type code and mode code (types, modes).
        location_valve: Valve of each location code, -1 for none (L,).
        location_chamber: Chamber of each location code: 0 cap, 1 rod, -1 both/none (L,).
        location_supply: Supply index of each location code, -1 for none (L,).
        location_joint: Joint index of each location code, -1 for none (L,).
        valve_supply: Supply index of each valve (n_v,).
        valve_joint: Joint index of each valve (n_v,).
        fade: Weight change per sample, period / FADE_TIME [-].
    """

    actions: np.ndarray
    location_valve: np.ndarray
    location_chamber: np.ndarray
    location_supply: np.ndarray
    location_joint: np.ndarray
    valve_supply: np.ndarray
    valve_joint: np.ndarray
    fade: float


class AccommodationState(NamedTuple):
    """Updated in place (n_v valves).

    Attributes:
        alarm: The law's own bank's current alarm (ALARM_SIZE,) (NaN: none).
        p1: The chamber-1 pressures the law sees (virtual sensor) (n_v,) [Pa].
        p2: The chamber-2 pressures the law sees (n_v,) [Pa].
        supply: The bank's supply-pressure input: NaN, no such sensor read (n_v,) [Pa].
        switch: The bank's detector-flag input: NaN, none (n_v,).
        active: The accommodation code applied at the last sample (1,).
        held: The verdict being accommodated: alarm row (ALARM_SIZE,), NaN type for none.
        weight: Its weight, faded between 0 and 1 (1,) [-].
        virtual: The command the law's observers advance on (n_v,) [V] (`seen_command`).
    """

    alarm: np.ndarray
    p1: np.ndarray
    p2: np.ndarray
    supply: np.ndarray
    switch: np.ndarray
    active: np.ndarray
    held: np.ndarray
    weight: np.ndarray
    virtual: np.ndarray


class AccommodatingLaw(NamedTuple):
    """The law as the compiled loop calls it: BC2's three fields, its bank, its accommodation."""

    params: BacksteppingParams
    state: BacksteppingState
    work: BacksteppingWork
    bank_params: BankParams
    bank_state: BankState
    bank_work: PlantWorkspace
    accommodation: AccommodationParams
    memory: AccommodationState


def accommodation_params(robot: Robot, period: float) -> AccommodationParams:
    """The map from an alarm's codes to what the law corrects where, for `robot`.

    Args:
        robot: The robot's declared model.
        period: Controller period T [s].
    """
    actions = np.zeros((len(FAULT_TYPES), len(MODES)), dtype=np.int64)
    for (kind, mode), action in FAULT_ACTIONS.items():
        actions[type_code(kind), MODES.index(mode)] = action
    names = location_names(robot)
    valves = [spec.name for spec in robot.valve_actuators]
    supply_names = list(supplies(robot))
    location_valve = np.full(len(names), -1, dtype=np.int64)
    location_chamber = np.full(len(names), -1, dtype=np.int64)
    location_supply = np.full(len(names), -1, dtype=np.int64)
    location_joint = np.full(len(names), -1, dtype=np.int64)
    for code, name in enumerate(names):
        head, _, tail = name.partition(" ")
        if name in valves:
            location_valve[code] = valves.index(name)
        elif head in valves and tail in CHAMBERS:
            location_valve[code] = valves.index(head)
            location_chamber[code] = CHAMBERS.index(tail)
        elif head == "supply" and tail in supply_names:
            location_supply[code] = supply_names.index(tail)
        elif name in robot.joint_names:
            location_joint[code] = list(robot.joint_names).index(name)
    valve_supply = np.zeros(len(valves), dtype=np.int64)
    for s, name in enumerate(supply_names):
        valve_supply[supplies(robot)[name]] = s
    valve_joint = np.array([spec.joint_index for spec in robot.valve_actuators], dtype=np.int64)
    return AccommodationParams(actions, location_valve, location_chamber, location_supply,
                               location_joint, valve_supply, valve_joint,
                               min(1.0, period / FADE_TIME))


#: (type, mode) -> accommodation; every other pair (unknown, position sensors, stuck or noisy
#: pressure sensors) is NONE: BC2 as it is.
FAULT_ACTIONS = {
    ("pressure_sensor", "bias"): SENSOR_BIAS,
    ("pressure_sensor", "gain"): SENSOR_GAIN,
    ("internal_leakage", ""): INTERNAL,
    ("external_leakage", ""): EXTERNAL,
    ("supply_pressure_drop", ""): SUPPLY,
    ("valve_gain_loss", ""): GAIN_LOSS,
    ("valve_bias", ""): BIAS,
    ("position_sensor", "stuck"): HOLD,
}


def accommodation_memory(n_v: int) -> AccommodationState:
    """Fresh memory for n_v valves (no alarm)."""
    nan = np.full(n_v, np.nan)
    return AccommodationState(empty_alarm(), np.zeros(n_v), np.zeros(n_v), nan, nan.copy(),
                              np.zeros(1), empty_alarm(), np.zeros(1), np.zeros(n_v))


# --------------------------------------------------------------------------- per sample
@per_sample_inline
def current_action(acc: AccommodationParams, alarm: np.ndarray) -> int:
    """The accommodation code of `alarm` (NONE for no alarm, an unknown or a NaN magnitude).

    A hold (stuck position sensor) needs no magnitude.
    """
    if not math.isfinite(alarm[TYPE]) or not alarm[LOCATION] >= 0.0:
        return NONE
    action = acc.actions[int(alarm[TYPE]), int(alarm[MODE])]
    if action != HOLD and not math.isfinite(alarm[MAGNITUDE]):
        return NONE
    return action


@per_sample_inline
def same_verdict(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether alarm rows a and b name the same type, location and mode."""
    return a[TYPE] == b[TYPE] and a[LOCATION] == b[LOCATION] and a[MODE] == b[MODE]


@per_sample
def fade(acc: AccommodationParams, memory: AccommodationState) -> int:
    """The accommodation of this sample: the held verdict, faded in or out (A205).

    The current alarm's verdict, if it is one the law accommodates, fades in (its magnitude
    follows the alarm's latest estimate); any other verdict first fades the held one out, then
    takes its place. Returns the held verdict's code, NONE once its weight is 0.
    """
    alarm, held, w = memory.alarm, memory.held, memory.weight
    wanted = current_action(acc, alarm)
    if wanted != NONE and same_verdict(alarm, held):
        w[0] = min(1.0, w[0] + acc.fade)
        held[MAGNITUDE] = alarm[MAGNITUDE]
    else:
        w[0] = max(0.0, w[0] - acc.fade)
        if w[0] == 0.0:
            for k in range(held.shape[0]):
                held[k] = alarm[k] if wanted != NONE else math.nan
    if w[0] == 0.0:
        return NONE
    return current_action(acc, held)


@per_sample
def virtual_sensors(acc: AccommodationParams, memory: AccommodationState, action: int,
                    p1: np.ndarray, p2: np.ndarray) -> None:
    """The pressures the law sees: the measured ones, a diagnosed sensor fault removed."""
    for i in range(p1.shape[0]):
        memory.p1[i], memory.p2[i] = p1[i], p2[i]
    if action != SENSOR_BIAS and action != SENSOR_GAIN:
        return
    code = int(memory.held[LOCATION])
    i, chamber = acc.location_valve[code], acc.location_chamber[code]
    if i < 0 or chamber < 0:
        return
    m = memory.weight[0] * memory.held[MAGNITUDE]
    seen = memory.p1 if chamber == 0 else memory.p2
    if action == SENSOR_BIAS:
        seen[i] = seen[i] - m
    elif 1.0 + m > 0.0:
        seen[i] = seen[i] / (1.0 + m)


@per_sample_inline
def authority_at(params: BacksteppingParams, i: int, c: float, p1: float, p2: float,
                 positive: bool, supply: float) -> float:
    """f1 of valve i with the supply pressure `supply` [Pa] (the model's otherwise) [N/(s V)]."""
    act = params.model.actuators
    s1, s2 = stiffness(act, i, c)
    pr = act.return_pressure[i]
    if positive:
        r1, r2 = math.sqrt(max(supply - p1, 0.0)), math.sqrt(max(p2 - pr, 0.0))
    else:
        r1, r2 = math.sqrt(max(p1 - pr, 0.0)), math.sqrt(max(supply - p2, 0.0))
    return act.valve_gain[i] * (s1 * r1 + s2 * r2)


@per_sample
def supply_ratio(params: BacksteppingParams, i: int, c: float, p1: float, p2: float,
                 positive: bool, drop: float) -> float:
    """f1(Ps) / f1(Ps - drop) of valve i, at most SUPPLY_RATIO_MAX [-]."""
    ps = params.model.actuators.supply_pressure[i]
    nominal = authority_at(params, i, c, p1, p2, positive, ps)
    reduced = authority_at(params, i, c, p1, p2, positive, ps - drop)
    return nominal / reduced if reduced * SUPPLY_RATIO_MAX > nominal else SUPPLY_RATIO_MAX


@per_sample
def leakage_rate(params: BacksteppingParams, i: int, c: float, p1: float, p2: float,
                 chamber: int, coefficient: float, internal: bool) -> float:
    """Force rate the diagnosed leakage takes from valve i's actuator [N/s].

    Internal: f3 C (cap to rod); external from the cap: s1 C sqrt(P1 - Pr); from the rod, the
    force rises: -s2 C sqrt(P2 - Pr).
    """
    act = params.model.actuators
    if internal:
        return leakage_regressor(act, i, c, p1, p2) * coefficient
    s1, s2 = stiffness(act, i, c)
    pr = act.return_pressure[i]
    if chamber == 0:
        return s1 * coefficient * math.sqrt(max(p1 - pr, 0.0))
    return -s2 * coefficient * math.sqrt(max(p2 - pr, 0.0))


@per_sample
def corrected(params: BacksteppingParams, work: BacksteppingWork, acc: AccommodationParams,
              memory: AccommodationState, action: int, i: int, command: float) -> float:
    """Valve i's command for the law's u_v = `command`, the held valve fault inverted, unclipped.

    Valves the held fault does not act on keep u_v.
    """
    code = int(memory.held[LOCATION])
    w = memory.weight[0]
    m = w * memory.held[MAGNITUDE]
    act = params.model.actuators
    c, p1, p2 = work.plant.length[i], memory.p1[i], memory.p2[i]
    if action == SUPPLY:
        supply = acc.location_supply[code]
        if supply < 0 or acc.valve_supply[i] != supply:
            return command
        ratio = supply_ratio(params, i, c, p1, p2, command >= 0.0, m)
        upper = supply_ratio(params, i, c, p1, p2, command >= 0.0,
                             m * (1.0 + MAGNITUDE_UNCERTAINTY))
        return command * (1.0 + max(2.0 * ratio - upper - 1.0, 0.0))  # the correction's lower bound
    if action == HOLD:
        if acc.valve_joint[i] == acc.location_joint[code]:
            return (1.0 - w) * command  # faded to the valve's null: the joint holds (A203)
        return command
    if i != acc.location_valve[code]:
        return command
    if action == GAIN_LOSS:
        remaining = 1.0 - w * (1.0 - memory.held[MAGNITUDE])  # faded factor [-]
        return command / max(remaining, GAIN_FLOOR)
    if action == BIAS:
        return command - m
    if action == INTERNAL or action == EXTERNAL:
        rate = leakage_rate(params, i, c, p1, p2, acc.location_chamber[code], m,
                            action == INTERNAL)
        authority = authority_at(params, i, c, p1, p2, command >= 0.0, act.supply_pressure[i])
        return command + rate / max(authority, params.min_authority)
    return command


@per_sample
def virtual_actuator(params: BacksteppingParams, work: BacksteppingWork,
                     acc: AccommodationParams, memory: AccommodationState, action: int,
                     u: np.ndarray) -> None:
    """The applied command from the law's u_v (in place), saturated: the fault inverted."""
    for i in range(u.shape[0]):
        u[i] = limited_command(params.model.actuators, i,
                               corrected(params, work, acc, memory, action, i, u[i]))


@per_sample
def seen_command(params: BacksteppingParams, work: BacksteppingWork,
                 acc: AccommodationParams, memory: AccommodationState, action: int,
                 u: np.ndarray) -> None:
    """The command the law's observers advance on (A202).

    u_v, or where the corrected command saturated, the healthy valve's command that the
    saturated one amounts to. Without it a saturated correction would leave the observers
    believing in force rate the faulty valve did not deliver (an observer windup). A bias or a
    leakage keeps the offset u - u_v, a gain loss or a supply drop the ratio u / u_v; a hold
    keeps u_v.
    """
    act = params.model.actuators
    for i in range(u.shape[0]):
        wanted = memory.virtual[i]
        if action == HOLD or u[i] == wanted:
            continue
        unclipped = corrected(params, work, acc, memory, action, i, wanted)
        if unclipped == u[i]:
            continue  # not saturated: the observers see u_v itself
        if action == GAIN_LOSS or action == SUPPLY:
            memory.virtual[i] = wanted * u[i] / unclipped if unclipped != 0.0 else wanted
        else:  # a bias or a leakage: the offset u - u_v is kept
            memory.virtual[i] = wanted + (u[i] - unclipped)
        memory.virtual[i] = limited_command(act, i, memory.virtual[i])


@per_sample
def accommodating_step(
    params: BacksteppingParams, state: BacksteppingState, work: BacksteppingWork,
    bank_params: BankParams, bank_state: BankState, bank_work: PlantWorkspace,
    acc: AccommodationParams, memory: AccommodationState, t: float, q: np.ndarray,
    p1: np.ndarray, p2: np.ndarray, u: np.ndarray,
) -> None:
    """One sample at t [s]: accommodate the current alarm, run BC2, then diagnose (module doc).

    The bank sees the measured q, P1, P2 and the applied (saturated) command, as the loop's
    diagnoser does; its alarm acts from the next sample.
    """
    action = fade(acc, memory)
    memory.active[0] = action
    virtual_sensors(acc, memory, action, p1, p2)
    backstepping_command(params, state, work, t, q, memory.p1, memory.p2, u)
    if action == NONE or action == SENSOR_BIAS or action == SENSOR_GAIN:
        advance_estimators(params, state, work, q, u)
    else:
        for i in range(u.shape[0]):
            memory.virtual[i] = u[i]
        virtual_actuator(params, work, acc, memory, action, u)
        seen_command(params, work, acc, memory, action, u)
        advance_estimators(params, state, work, q, memory.virtual)
    for i in range(u.shape[0]):
        u[i] = limited_command(params.model.actuators, i, u[i])
    online_bank_step(bank_params, bank_state, bank_work, t, q, p1, p2, u, memory.supply,
                     memory.switch, memory.alarm)


@per_sample_inline
def accommodating_estimates(law: AccommodatingLaw) -> Estimates:
    """BC2's estimates (x4_hat, x5_hat, C_t_hat = 0, s = 0), views of its state."""
    state = law.state
    return Estimates(state.mismatched[:, 2], state.matched[:, 1], state.leakage, state.switch)


register_law(AccommodatingLaw, accommodating_step, accommodating_estimates)


class AccommodatingController(BacksteppingController):
    """BC2 with its own online residual bank and the accommodation of its alarms.

    The bank's parameters are `residual_bank`'s defaults (stated noise 1e-4 rad, 2e4 Pa;
    valve-gain tolerance 15 %; A200).
    """

    def __init__(self, context: ControllerContext) -> None:
        super().__init__(context, VARIANTS[BC2])
        self.robot, self.period = context.robot, context.period
        self.bank_settings = check_parameters("controller diagnose_accommodate",
                                              ResidualBank.parameters, {})
        self.accommodation = accommodation_params(context.robot, context.period)
        self.reset_bank()

    def reset_bank(self) -> None:
        """A fresh bank and no alarm."""
        self.bank = online_bank(self.robot, self.params.model, self.period, self.bank_settings)
        self.memory = accommodation_memory(self.params.k3.shape[0])

    def reset(self) -> None:
        """Forget everything learnt, the diagnosis included."""
        super().reset()
        if hasattr(self, "accommodation"):
            self.reset_bank()

    def step(self, t: float, q: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
        """Valve voltages (n_v,) [V] for the sample at t [s]."""
        u = np.zeros(self.params.k3.shape[0])
        accommodating_step(
            self.params, self.state, self.work, *self.bank, self.accommodation, self.memory,
            float(t), np.ascontiguousarray(q, float), np.ascontiguousarray(p1, float),
            np.ascontiguousarray(p2, float), u,
        )
        return u

    def alarm(self) -> np.ndarray:
        """The law's own current alarm row (`hydftc.diagnosers.alarms`), a copy (ALARM_SIZE,)."""
        return self.memory.alarm.copy()

    def compiled(self) -> AccommodatingLaw:  # type: ignore[override]
        """The law for the compiled loop."""
        return AccommodatingLaw(self.params, self.state, self.work, *self.bank,
                                self.accommodation, self.memory)


def diagnose_accommodate(context: ControllerContext) -> AccommodatingController:
    """BC2 that isolates faults with its own residual bank and accommodates what it isolates."""
    return AccommodatingController(context)

