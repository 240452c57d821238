"""Write docs/guide/config-keys.md: every config key of the schema with its kind, unit and range.

Run ``python docs/gen_config_keys.py`` after changing ``hydftc.simulation.config.SCHEMA`` or a fault
type; ``tests/test_docs.py`` fails while the committed page differs from what this script writes.
The kind, default, unit and range come from the schema itself; what the schema does not say (how
many values a list takes, and the unit per actuator type where it depends on it) is in
``SCOPES`` below, and a schema key without an entry there is an error.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from hydftc.core.schema import Field
from hydftc.faults import COMMON_FIELDS, fault_types
from hydftc.scenario.contact import contact_kinds
from hydftc.scenario.reference_kinds import reference_kinds
from hydftc.simulation.config import SCHEMA, Tagged

PAGE = Path(__file__).parent / "guide" / "config-keys.md"

JOINT = "one, or one per joint (n)"
VALVE = "one, or one per valve (n_v)"
JOINT_OF_VALVE = "one, or one per joint (n); each valve takes its joint's"
ONE = "one"

#: Dotted key -> (how many values, note on units per actuator type or on the value). The
#: differentiator keys are written once with ``*`` for the three differentiators.
SCOPES: dict[str, tuple[str, str]] = {
    "robot.urdf": (ONE, "a shipped robot by name (`hyq_leg`) or a path, relative to the config"),
    "simulation.duration": (ONE, ""),
    "simulation.controller_period": (ONE, "the controller's sample period T"),
    "simulation.plant_step": (ONE, "RK4's step (`bs3` chooses its own)"),
    "simulation.integrator": (ONE, "`bs3` chooses its own steps within each sample"),
    "simulation.rtol": (ONE, "`bs3` only"),
    "simulation.atol": (ONE, "`bs3` only; of 1 rad, 1 rad/s and the supply pressure"),
    "simulation.record_period": (ONE, "the record's sample period"),
    "simulation.orifice_transition": (ONE, "laminar transition pressure of the "
                                           "regularised orifice roots"),
    "simulation.pressure_tolerance": (ONE, "how far above P_s (the relief bound with the "
                                      "supply model) a pressure may go before the run stops"),
    "simulation.cavitation": (ONE, "whether the true plant's chambers cavitate; false: the "
                              "paper's, which may go below zero absolute (A158)"),
    "simulation.vapour_pressure": (ONE, "the chambers' cavitation floor, absolute "
                                   "(docs/assumptions.md A151)"),
    "simulation.cavitation_band": (ONE, "width of the floor's transition; below p_v - band "
                                   "the run stops (A151, A153)"),
    "simulation.air_fraction": (ONE, "entrained air by volume at 101325 Pa: the effective "
                                "bulk modulus falls with pressure (A150)"),
    "simulation.initial_velocity": (ONE, "start at the reference's velocity or at rest"),
    "simulation.on_limit": (ONE, "stop at an end stop, or run on it and report the contacts"),
    "reference.offset": (JOINT, "rad on a revolute or continuous joint (m on a prismatic one)"),
    "reference.amplitude": (JOINT, "rad (m on a prismatic joint)"),
    "reference.period": (JOINT, ""),
    "reference.phase": (JOINT, ""),
    "reference.kind": (ONE, "selects the keys below; `sinusoid` when absent"),
    "reference.terms[].joint": (ONE, "the joint this sinusoid moves, by name"),
    "reference.terms[].amplitude": (ONE, "rad (m on a prismatic joint)"),
    "reference.terms[].period": (ONE, ""),
    "reference.terms[].phase": (ONE, ""),
    "reference.interpolation": (ONE, "`spline`: quintic spline through the samples; "
                                "`minimum_jerk`: at rest at each sample"),
    "reference.waypoints[].time": (ONE, "strictly increasing along the list"),
    "reference.waypoints[].position": ("one per joint (n)", "rad (m on a prismatic joint)"),
    "reference.file": (ONE, "`.csv`, `.parquet`, `.h5` or `.hdf5`, relative to the config"),
    "reference.time_column": (ONE, "the other columns are found by joint name"),
    "disturbances.joint_friction": (ONE, "the joints' viscous and Coulomb friction (URDF "
                                         "`<dynamics>`)"),
    "disturbances.actuator_friction": (ONE, "the actuators' friction (`<hydftc:friction>`)"),
    "disturbances.joint_velocity_scale": (ONE, "tanh scale of the joints' Coulomb friction"),
    "disturbances.actuator_velocity_scale": (
        ONE, "tanh scale of the actuators' Coulomb friction; one value for every actuator, "
             "read in m/s for a cylinder and in rad/s for a rotary actuator or a motor"),
    "disturbances.external_force": (ONE, "(x, y, z) at the end effector, world frame"),
    "disturbances.external_force_profile": (ONE, ""),
    "disturbances.external_force_onset": (ONE, ""),
    "disturbances.external_force_rate": (ONE, "rate of the ramp or exponential profile"),
    "disturbances.matched.interpretation": (ONE, "what the amplitudes are: a pressure rate "
                                                 "(Pa/s) or a force rate (N/s)"),
    "disturbances.matched.amplitudes": ("one per sinusoid, on every valve",
                                        "Pa/s (`pressure_rate`) or N/s (`force_rate`)"),
    "disturbances.matched.periods": ("one per sinusoid", "as many as amplitudes"),
    "supply.model": (ONE, "the true plant's supply: `ideal` (constant P_s) or `pump` (A154)"),
    "supply.pump_displacement": (ONE, "fixed-displacement pump D (pump model)"),
    "supply.pump_speed": (ONE, "pump speed omega; its flow is D omega"),
    "supply.relief_pressure": (ONE, "relief valve's cracking pressure"),
    "supply.relief_gain": (ONE, "relief valve's flow per pressure above cracking k_r"),
    "supply.line_volume": (ONE, "oil volume of pump, lines and manifold"),
    "supply.accumulator_volume": (ONE, "accumulator gas volume at pre-charge (0: none)"),
    "supply.accumulator_precharge": (ONE, "accumulator gas pre-charge, below the relief "
                                     "pressure"),
    "supply.polytropic_exponent": (ONE, "n of the accumulator gas, p V^n = const"),
    "valve.model": (ONE, "the true plant's valves"),
    "valve.natural_frequency": (VALVE, "spool w_n of `second_order`"),
    "valve.damping_ratio": (VALVE, "spool zeta of `second_order`"),
    "valve.deadband": (VALVE, "half-width of the command's overlap"),
    "mismatch.mass_scale": (JOINT, "factor on each body's mass and inertia in the controller's "
                                   "model"),
    "mismatch.bulk_modulus_scale": (ONE, "factor in the controller's model"),
    "mismatch.valve_gain_scale": (ONE, "factor on k_q in the controller's model"),
    "controller.k1": (JOINT, "position gain"),
    "controller.k2": (JOINT, "velocity gain"),
    "controller.k3": (JOINT_OF_VALVE, "force gain, for every actuator type"),
    "controller.mismatched_bandwidth": (JOINT, "observer (19)"),
    "controller.matched_bandwidth": (JOINT_OF_VALVE, "observer (21)"),
    "controller.identifier_gain": (VALVE, "Gamma of eq. (24), m^6/(N^2 Pa s) for every "
                                          "actuator type (`hydftc calibrate` writes it)"),
    "controller.leakage_max": (ONE, "upper bound of the identified C_t, every valve"),
    "controller.detection_threshold": (VALVE, "rho of eq. (26): N/s for a cylinder, N m/s "
                                              "for a rotary actuator or a motor"),
    "controller.detection_ignore_until": (ONE, "no detection before this time"),
    "controller.detection_hold_time": (ONE, "the residual must stay over rho this long "
                                            "before the flag sets"),
    "controller.min_authority": (
        ONE, "floor on the valve authority f1 in u = (...)/f1, **one scalar for every "
             "actuator**: N/(s V) for a cylinder, but f1 is in N m/(s V) for a rotary actuator "
             "or a motor, whose f1 may be far from a cylinder's; check it against each "
             "actuator's f1"),
    "controller.valve_model": (ONE, "what the controller assumes of the spool"),
    "controller.params": ("one table", "a `hydftc.controllers.law` law's parameters, each of "
                                       "the shape it declares (`n`, `n_v`, ...)"),
    "controller.*_differentiator.order": (ONE, "Levant differentiator order"),
    "controller.rate_differentiator.lipschitz": (
        JOINT, "on q: rad/s^(order+1) (m/s^(order+1) on a prismatic joint)"),
    "controller.force_differentiator.lipschitz": (
        JOINT_OF_VALVE,
        "on the actuator force x3: N/s^(order+1) for a cylinder, N m/s^(order+1) for a rotary "
        "actuator or a motor"),
    "controller.alpha2_differentiator.lipschitz": (
        JOINT_OF_VALVE,
        "on the desired force alpha2: N/s^(order+1) for a cylinder, N m/s^(order+1) for a "
        "rotary actuator or a motor"),
    "diagnosis.diagnoser": (ONE, "the diagnoser run in the loop every controller sample, a name "
                                 "of `hydftc.diagnosers.registry` (its alarm is recorded; it "
                                 "changes nothing the controller computes)"),
    "noise.position_std": (ONE, "on every joint's measurement"),
    "noise.pressure_std": (ONE, "on every chamber's measurement"),
    "noise.seed": (ONE, ""),
    "metrics.healthy_window": (ONE, "[start, end] of the healthy window"),
    "metrics.faulty_window": (ONE, "[start, end] of the faulty window"),
    "metrics.transient_window": (ONE, "length of the window after each fault onset"),
}

def schema_keys(
    schema: Mapping[str, Any] = SCHEMA, prefix: str = ""
) -> Iterator[tuple[str, Field]]:
    """Every dotted key of the schema with its field (the fault list excluded)."""
    for name, value in schema.items():
        key = f"{prefix}{name}"
        if isinstance(value, Field):
            yield key, value
        elif isinstance(value, Mapping):
            yield from schema_keys(value, key + ".")
        elif isinstance(value, list) and value and isinstance(value[0], Tagged):
            continue  # the faults and contacts: one table per type or kind below
        elif isinstance(value, Tagged):
            continue  # the reference: one table per kind below
        else:
            raise TypeError(f"{key}: unexpected schema entry {value!r}")


def scope(key: str) -> tuple[str, str]:
    """How many values `key` takes and its note (`SCOPES`)."""
    if key in SCOPES:
        return SCOPES[key]
    parts = key.split(".")
    if len(parts) == 3 and parts[1].endswith("_differentiator"):
        wildcard = f"{parts[0]}.*_differentiator.{parts[2]}"
        if wildcard in SCOPES:
            return SCOPES[wildcard]
    raise KeyError(f"{key} has no entry in SCOPES of {Path(__file__).name}: add one")


def _number(x: float) -> str:
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:g}"


def _default(field: Field) -> str:
    if field.default is None:
        return "required"
    if isinstance(field.default, str):
        return f'`"{field.default}"`' if field.default else '`""`'
    if isinstance(field.default, bool):
        return f"`{str(field.default).lower()}`"
    if isinstance(field.default, dict):
        return "`{}`"
    if isinstance(field.default, list | tuple):
        return "`[" + ", ".join(_number(float(v)) for v in field.default) + "]`"
    return f"`{_number(float(field.default))}`"


def _allowed(field: Field) -> str:
    if field.choices:
        return ", ".join(f"`{c}`" for c in field.choices)
    if field.kind in ("str", "path", "bool", "table"):
        return {"str": "a string", "path": "a path", "bool": "true or false",
                "table": "name = number or array"}[field.kind]
    left = "(" if field.low_open else "["
    text = f"{left}{_number(field.low)}, {_number(field.high)}]"
    if field.length is not None:
        text += f", {field.length} values"
    return text


def _cell(text: str) -> str:
    return text.replace("|", "\\|") if text else "-"


def _row(key: str, field: Field, count: str, note: str) -> str:
    unit = f"`{field.unit}`" if field.unit else "-"
    cells = (f"`{key}`", field.kind, _default(field), unit, _allowed(field), count, note)
    return "| " + " | ".join(_cell(c) for c in cells) + " |"


HEADER = ("| key | kind | default | unit | allowed | values | notes |",
          "|---|---|---|---|---|---|---|")


def kind_keys(schema: Mapping[str, Any], prefix: str) -> Iterator[tuple[str, Field]]:
    """The dotted keys of one reference kind; an array of tables as ``key[].field``."""
    for name, value in schema.items():
        if isinstance(value, Field):
            yield f"{prefix}{name}", value
        else:
            yield from kind_keys(value[0], f"{prefix}{name}[].")


def reference_lines() -> list[str]:
    """The ``[reference]`` section: one table per kind."""
    lines = ["", "## `[reference]`", "",
             "`kind` selects the reference's keys (see [References](references.md)).", ""]
    for name in reference_kinds.names():
        lines += ["", f"### `kind = \"{name}\"`", "", *HEADER]
        for key, field in kind_keys(reference_kinds.schema(name), "reference."):
            lines.append(_row(key, field, *scope(key)))
    return lines


def render() -> str:
    """The page's Markdown."""
    lines = [
        "# Config keys",
        "",
        "<!-- Generated by docs/gen_config_keys.py from hydftc.simulation.config.SCHEMA and",
        "     the fault types; do not edit by hand. -->",
        "",
        "Every key of a scenario file, as the loader checks it: its kind (`floats` is a number",
        "or a list of numbers), its default (*required*: no default), its unit, the allowed",
        "range and how many values a list may have. *values* says whether a key takes one value",
        "for the whole robot, one per joint (n) or one per valve (n_v: one per cylinder where",
        "each cylinder has a valve, one per valve group); a single number is always accepted",
        "and broadcast. Where the unit depends on the actuator type (cylinder, rotary vane",
        "actuator, motor) the notes say so: see [Actuator settings](actuator-settings.md).",
        "",
        "Unknown keys are refused with the nearest valid one; `--set key=value` overrides any",
        "key from the command line.",
        "",
    ]
    section = None
    for key, field in schema_keys():
        top = key.split(".")[0]
        if top != section:
            section = top
            lines += ["", f"## `[{top}]`", "", *HEADER]
        count, note = scope(key)
        lines.append(_row(key, field, count, note))
    lines += reference_lines()
    lines += [
        "",
        "## `[[faults]]`",
        "",
        "Each fault is one `[[faults]]` table; `type` selects its schema. The fields every type",
        "has:",
        "",
        *HEADER,
    ]
    for name, field in COMMON_FIELDS.items():
        lines.append(_row(f"faults[].{name}", field, ONE, ""))
    for name in fault_types.names():
        schema = fault_types.schema(name)
        lines += ["", f"### `type = \"{name}\"`", "", *HEADER]
        for key, field in schema.items():
            if key in COMMON_FIELDS:
                continue
            lines.append(_row(f"faults[].{key}", field, ONE, ""))
    return "\n".join(lines + _contact_lines()) + "\n"


#: Notes on the `[[contact]]` keys (docs/assumptions.md A160-A162).
CONTACT_NOTES = {
    "kind": "`plane`: ground with friction (A160, A161); `soil`: cutting resistance (A162)",
    "frame": "a URDF link or frame of the robot; its origin is the contact point",
    "point": "a point of the plane, world frame",
    "normal": "the plane's normal, out of the ground (normalised when read)",
    "stiffness": "normal stiffness k",
    "damping": "Hunt-Crossley alpha: F_n = max(0, k d (1 + alpha d_dot))",
    "slip_velocity": "regularisation v_s of the friction (plane) or the resistance (soil)",
    "friction": "Coulomb coefficient mu",
    "width": "cutting width w of the bucket",
    "density": "soil density rho (unit weight rho g)",
    "cohesion": "soil cohesion c",
    "weight_factor": "N_gamma of the Fundamental Earthmoving Equation",
    "cohesion_factor": "N_c",
    "inertia_factor": "N_a of McKyes' inertial term",
}


def _contact_lines() -> list[str]:
    """The `[[contact]]` section: the fields of each kind."""
    lines = [
        "",
        "## `[[contact]]`",
        "",
        "Each contact of the true plant with the ground or soil is one `[[contact]]` table;",
        "`kind` selects its schema. The controllers and diagnosers never see the force.",
    ]
    for name in contact_kinds.names():
        lines += ["", f"### `kind = \"{name}\"`", "", *HEADER]
        for key, field in contact_kinds.schema(name).items():
            lines.append(_row(f"contact[].{key}", field, ONE, CONTACT_NOTES[key]))
    return lines


def main() -> int:
    """Write the page (or with ``--check``, exit 1 if it is stale)."""
    text = render()
    if "--check" in sys.argv[1:]:
        if not PAGE.exists() or PAGE.read_text(encoding="utf-8") != text:
            print(f"{PAGE} is stale: run python docs/gen_config_keys.py", file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
