"""Which faults the sensors can tell apart, from the model's structure alone.

A fault signature matrix (Blanke, Kinnaert, Lunze and Staroswiecki, "Diagnosis and
Fault-Tolerant Control", Springer; Gertler 1998) over the structured residuals of
`hydftc.diagnosers.residuals`, per valve i and joint j:

* r_A,i, r_B,i: the chamber flow balances; r_sum,i = r_A,i + r_B,i, in which internal leakage
  cancels (it leaves chamber 1 into chamber 2);
* r_F,j: the force balance of joint j, when the load is known;
* r_P,i = Ps_meas,i - Ps_nom,i: the residual of a supply-pressure sensor at valve i's supply
  port, where the robot declares one (``<hydftc:supply_sensor>``) or in the what-if table.

A fault enters a residual if its term appears in that residual's equation. Valve-side faults
depend on the valve's mode: the supply feeds chamber 1 when u > 0 (mode A) and chamber 2 when
u < 0 (mode B), so a supply drop enters r_A in mode A and r_B in mode B; at the valve's null
(mode 0, u = 0, passed whenever a joint reverses) a critically lapped valve passes no flow, so
a supply drop and a gain loss (both proportional to the valve flow) enter nothing there, while a
null bias (an opening at u = 0) does: the two are told apart by mode 0 (docs/assumptions.md
A131). A fault's
signature is the set of (residual, mode) it enters over the modes that occur; two faults whose
signatures are equal cannot be told apart by any residual of this set in any of those modes
(structurally not isolable); a fault with an empty signature is not detectable. Structural
isolability is necessary, not sufficient: it says a difference exists in some mode, not that
it is large against the noise in the time the run spends there.

Which joint's force balance a position sensor or a pressure sensor enters, and which valve's
chamber balances a position sensor enters, is read from the robot: the sparsity of the actuator
Jacobian J_v(q) and of dM/dq, dg/dq at a few configurations in the joint ranges.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from hydftc.core.errors import ConfigError
from hydftc.faults.catalogue import supplies
from hydftc.model.robot import Robot
from hydftc.scenario.reference import sampled
from hydftc.scenario.reference_kinds import reference_kinds

MODES = ("A", "B", "0")
#: The modes in which the valve passes flow (u != 0): where a supply drop and a gain loss act.
FLOW_MODES = ("A", "B")
#: Times at which a reference other than a sinusoid is sampled for its joints' directions.
MOTION_SAMPLES = 2001
#: Relative size below which a Jacobian or dynamics entry counts as structurally zero [-].
STRUCTURAL_ZERO = 1e-9
#: Configurations the sparsity is read at (seeded draws within the joint ranges) [-].
SPARSITY_POSES = 5
#: Finite-difference step of dM/dq, dg/dq [rad].
SPARSITY_STEP = 1e-4


class Fault(NamedTuple):
    """One (type, location) of the table.

    Attributes:
        fault_type: Registered fault type name.
        location: Actuator, "actuator chamber", joint or "supply name".
        actuator: The valve it belongs to (for the table's grouping), or "" for a supply.
    """

    fault_type: str
    location: str
    actuator: str

    @property
    def label(self) -> str:
        """"type location"."""
        return f"{self.fault_type} {self.location}"


class Row(NamedTuple):
    """One fault's line of the isolability table.

    Attributes:
        fault: The fault.
        detectable: Whether its signature is non-empty.
        signature: Its (residual, mode) set, as text.
        confused: The faults with the same signature (labels), sorted.
        reason: Why, in words.
    """

    fault: Fault
    detectable: bool
    signature: str
    confused: tuple[str, ...]
    reason: str


class Structure(NamedTuple):
    """The structural facts the signatures are read from.

    Attributes:
        drives: drives[i, j]: valve i's cylinders move joint j (J_v sparsity) (n_v, n).
        coupled: coupled[j, k]: joint j's force balance depends on q_k (M, g sparsity) (n, n).
        modes: Valve modes that occur, per valve (a subset of MODES).
        supply_of: Supply name of each valve.
        sensed: Whether a supply-pressure sensor measures each valve's supply port.
    """

    drives: np.ndarray
    coupled: np.ndarray
    modes: tuple[tuple[str, ...], ...]
    supply_of: tuple[str, ...]
    sensed: tuple[bool, ...] = ()


def motion_modes(moving: Sequence[bool]) -> tuple[tuple[str, ...], ...]:
    """Valve modes per valve: A, B and the null 0 where its joint moves both ways, else A."""
    return tuple(MODES if m else MODES[:1] for m in moving)


def reference_motion(robot: Robot, amplitude: Sequence[float] | float) -> tuple[bool, ...]:
    """Whether each valve's joint moves both ways under a sinusoidal reference (amplitude != 0).

    Raises:
        ConfigError: If `amplitude` does not have one value per joint.
    """
    amp = np.broadcast_to(np.asarray(amplitude, dtype=float), (robot.n,)) \
        if np.ndim(amplitude) == 0 else np.asarray(amplitude, dtype=float)
    if amp.shape != (robot.n,):
        raise ConfigError(f"reference amplitude has {amp.size} values; {robot.name} has "
                          f"{robot.n} joints")
    return tuple(bool(amp[spec.joint_index] != 0.0) for spec in robot.valve_actuators)


def structure(robot: Robot, moving: Sequence[bool], supply_sensor: bool | None = None) \
        -> Structure:
    """The robot's structural facts (module docstring) with the valves' motion.

    `supply_sensor`: None for the sensors the robot declares, True for a supply-pressure
    sensor at every valve's supply port (the what-if), False for none.
    """
    if len(moving) != len(robot.valve_actuators):
        raise ConfigError(f"motion: {len(moving)} values; {robot.name} has "
                          f"{len(robot.valve_actuators)} valves")
    rng = np.random.default_rng(0)
    lo, hi = np.asarray(robot.range_min), np.asarray(robot.range_max)
    n = robot.n
    drives = np.zeros((len(robot.valve_actuators), n), dtype=bool)
    coupled = np.eye(n, dtype=bool)
    for _ in range(SPARSITY_POSES):
        q = lo + (hi - lo) * rng.uniform(0.1, 0.9, n)
        jv = robot.valve_jacobian(q)
        drives |= np.abs(jv) > STRUCTURAL_ZERO * max(np.abs(jv).max(), 1.0)
        m0, g0 = robot.mass_matrix(q), robot.gravity(q)
        for k in range(n):
            dq = np.zeros(n)
            dq[k] = SPARSITY_STEP
            dm = np.abs(robot.mass_matrix(q + dq) - m0).max(axis=1)
            dg = np.abs(robot.gravity(q + dq) - g0)
            scale = STRUCTURAL_ZERO * max(np.abs(m0).max(), np.abs(g0).max(), 1.0)
            coupled[:, k] |= (dm > scale) | (dg > scale)
    supply_of = [""] * len(robot.valve_actuators)
    for name, members in supplies(robot).items():
        for i in members:
            supply_of[i] = name
    sensed = robot.supply_sensed if supply_sensor is None else \
        (bool(supply_sensor),) * len(robot.valve_actuators)
    return Structure(drives, coupled, motion_modes(moving), tuple(supply_of), tuple(sensed))


def catalogue_faults(robot: Robot, st: Structure | None = None) -> list[Fault]:
    """Every (type, location) of the built-in catalogue on `robot` (and `st`'s supply sensors)."""
    out = []
    sensed = robot.supply_sensed if st is None else st.sensed
    for i, spec in enumerate(robot.valve_actuators):
        name = spec.name
        out += [Fault("internal_leakage", name, name),
                Fault("external_leakage", f"{name} cap", name),
                Fault("external_leakage", f"{name} rod", name),
                Fault("valve_gain_loss", name, name), Fault("valve_bias", name, name),
                Fault("pressure_sensor", f"{name} cap", name),
                Fault("pressure_sensor", f"{name} rod", name),
                Fault("position_sensor", robot.joint_names[spec.joint_index], name)]
        if sensed[i]:
            out.append(Fault("supply_sensor", name, name))
    out += [Fault("supply_pressure_drop", f"supply {s}", "") for s in supplies(robot)]
    return out


def signature(fault: Fault, robot: Robot, st: Structure, load_known: bool = True,
              supply_sensor: bool | None = None) -> frozenset[tuple[str, str]]:
    """The (residual, mode) pairs `fault` enters (module docstring); mode "" for any.

    `supply_sensor` overrides `st.sensed` (True: every port sensed; False: none).
    """
    valves = [spec.name for spec in robot.valve_actuators]
    sensed = st.sensed if supply_sensor is None else (bool(supply_sensor),) * len(valves)
    out: set[tuple[str, str]] = set()

    def chamber(i: int, which: str, modes: Sequence[str] | None = None) -> None:
        for m in st.modes[i] if modes is None else [m for m in modes if m in st.modes[i]]:
            out.add((f"r_{which} {valves[i]}", m))

    def force(joints: np.ndarray) -> None:
        if load_known:
            out.update((f"r_F {robot.joint_names[j]}", "") for j in np.flatnonzero(joints))

    kind, location = fault.fault_type, fault.location
    if kind == "supply_pressure_drop":
        name = location.removeprefix("supply ")
        for i in (k for k, s in enumerate(st.supply_of) if s == name):
            chamber(i, "A", ["A"])
            chamber(i, "B", ["B"])
            chamber(i, "sum", FLOW_MODES)
            if sensed[i]:
                out.add((f"r_P {valves[i]}", ""))
        return frozenset(out)
    if kind == "supply_sensor":  # the flow residuals use the nominal Ps: r_P only
        out.add((f"r_P {location}", ""))
        return frozenset(out)
    if kind == "position_sensor":
        j = robot.joint_names.index(location)
        for k in np.flatnonzero(st.drives[:, j]).tolist():  # c(q), J_v(q) of its valves
            for which in ("A", "B", "sum"):
                chamber(k, which)
        force(st.coupled[:, j])
        return frozenset(out)
    valve, _, side = location.partition(" ")
    i = valves.index(valve)
    if kind == "internal_leakage":
        chamber(i, "A")
        chamber(i, "B")
    elif kind in ("external_leakage", "pressure_sensor"):
        chamber(i, "A" if side == "cap" else "B")
        chamber(i, "sum")
        if kind == "pressure_sensor":
            force(st.drives[i])
    else:  # valve_gain_loss (flow modes only), valve_bias (at the null too): both chambers
        for which in ("A", "B", "sum"):
            chamber(i, which, FLOW_MODES if kind == "valve_gain_loss" else None)
    return frozenset(out)


#: Why two types merge where the valve never reaches its null (a joint held on one side).
TIME_COURSE = {
    frozenset({"valve_gain_loss", "valve_bias"}):
        "the valve never passes its null (mode 0), where a bias opens it and a gain loss "
        "does nothing",
}


def isolability(robot: Robot, moving: Sequence[bool], load_known: bool = True,
                supply_sensor: bool | None = None) -> list[Row]:
    """The isolability table of the catalogue's faults on `robot` (module docstring).

    Args:
        robot: The robot.
        moving: Per valve, whether its joint moves both ways (both valve directions occur).
        load_known: Whether the force balances r_F are available (known load).
        supply_sensor: None: the supply-pressure sensors the robot declares; True: one at every
            valve's supply port (the what-if); False: none.
    """
    st = structure(robot, moving, supply_sensor)
    faults = catalogue_faults(robot, st)
    sigs = {f: signature(f, robot, st, load_known) for f in faults}
    rows = []
    for f in faults:
        same = sorted(g.label for g in faults if g != f and sigs[g] == sigs[f])
        rows.append(Row(f, bool(sigs[f]), _text(sigs[f]), tuple(same),
                        _reason(f, same, sigs[f], faults, st)))
    return rows


def _text(sig: frozenset[tuple[str, str]]) -> str:
    by_residual: dict[str, list[str]] = {}
    for residual, mode in sorted(sig):
        by_residual.setdefault(residual, []).append(mode)
    parts = []
    for residual, modes in by_residual.items():
        modes = sorted(modes, key=lambda m: MODES.index(m) if m in MODES else -1)
        suffix = "" if modes == [""] or modes == list(MODES) else f" ({', '.join(modes)})"
        parts.append(residual + suffix)
    return ", ".join(parts) or "none"


def _reason(f: Fault, same: Sequence[str], sig: frozenset[tuple[str, str]],
            faults: Sequence[Fault], st: Structure) -> str:
    if not sig:
        return "enters no residual of this sensor set"
    if not same:
        if f.fault_type == "internal_leakage":
            return "the only fault that leaves r_sum = r_A + r_B at zero"
        if f.fault_type == "valve_bias" and any(mode == "0" for _, mode in sig):
            return "signature unique: the only valve-side fault acting at the null (mode 0)"
        return "signature unique"
    types = {g.fault_type for g in faults if g.label in same} | {f.fault_type}
    remark = TIME_COURSE.get(frozenset(types))
    words = f"same residuals in every occurring valve direction ({_text(sig)})"
    if f.fault_type == "supply_pressure_drop" or any("supply" in s for s in same):
        words += "; the supply side is one chamber only while one valve direction occurs"
    return f"{words}; {remark}" if remark else words


def isolable_types(rows: Sequence[Row]) -> dict[str, bool]:
    """Per fault type of `rows`: whether every location of it is detectable and isolable."""
    out: dict[str, bool] = {}
    for r in rows:
        ok = r.detectable and not r.confused
        out[r.fault.fault_type] = out.get(r.fault.fault_type, True) and ok
    return out


def _sensor_text(robot: Robot, st: Structure) -> str:
    sensed = [spec.name for spec, s in zip(robot.valve_actuators, st.sensed, strict=True) if s]
    ps = f", Ps at the supply port of {', '.join(sensed)}" if sensed else ""
    return f"q per joint, P1, P2 per valve{ps}"


def _table(robot: Robot, moving: Sequence[bool], load_known: bool,
           supply_sensor: bool | None) -> list[str]:
    rows = isolability(robot, moving, load_known, supply_sensor)
    st = structure(robot, moving, supply_sensor)
    types = isolable_types(rows)
    isolable = [t for t, ok in types.items() if ok]
    lines = [f"Sensors: {_sensor_text(robot, st)}. Types isolable at every location: "
             f"{len(isolable)} of {len(types)} ({', '.join(isolable) or 'none'}).", "",
             "| actuator | fault | detectable | residuals it enters | cannot be told apart "
             "from | structural reason |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r.fault.actuator or '(supply)'} | {r.fault.label} | "
            f"{'yes' if r.detectable else 'no'} | {r.signature} | "
            f"{', '.join(r.confused) or '-'} | {r.reason} |")
    return lines


def markdown(robot: Robot, moving: Sequence[bool], load_known: bool = True) -> str:
    """The table for `robot` with its declared sensors, then with a supply-pressure sensor."""
    st = structure(robot, moving)
    modes = ", ".join(f"{spec.name}: {'A, B and 0' if len(m) == 3 else 'u > 0 only'}"
                      for spec, m in zip(robot.valve_actuators, st.modes, strict=True))
    lines = [f"Robot `{robot.name}` ({robot.path.name}); load "
             f"{'known (r_F used)' if load_known else 'unknown (no r_F)'}; valve modes: "
             f"{modes}.", "", "With the sensors the robot declares:", "",
             *_table(robot, moving, load_known, None)]
    if not all(st.sensed):
        lines += ["", "With a supply-pressure sensor at every valve's supply port "
                  "(`<hydftc:supply_sensor supply=\"main\"/>`):", "",
                  *_table(robot, moving, load_known, True)]
    return "\n".join(lines)


def motion_of_config(robot: Robot, config: Mapping[str, Any]) -> tuple[bool, ...]:
    """Per valve, whether the config's reference moves its joint both ways.

    A sinusoid by its amplitudes; another kind (resolved) by the signs of its rate at
    `MOTION_SAMPLES` times over the run.
    """
    reference = config.get("reference", {})
    if not isinstance(reference, Mapping):
        return reference_motion(robot, 0.0)
    if reference.get("kind", "sinusoid") == "sinusoid":
        return reference_motion(robot, reference.get("amplitude", 0.0))
    built = reference_kinds.build(reference, robot.joint_names)
    t = np.linspace(0.0, float(config["simulation"]["duration"]), MOTION_SAMPLES)
    rate = sampled(built, t)[1]  # (k, n) [rad/s]
    both = (rate.max(axis=0) > 0.0) & (rate.min(axis=0) < 0.0)  # (n,)
    return tuple(bool(both[spec.joint_index]) for spec in robot.valve_actuators)
