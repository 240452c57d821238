"""Short scenarios shared by test modules (importable: pytest puts tests/ on sys.path)."""

import json
from pathlib import Path

from hydftc.simulation.config import load_config
from hydftc.simulation.setup import build_scenario

PAPER_FIG = Path(__file__).parent.parent / "configs" / "paper_fig.toml"
#: The leg with a supply-pressure sensor (the robot a `supply_sensor` fault needs).
SENSED_LEG = Path(__file__).parent / "robots" / "hyq_leg_supply_sensor.urdf"

# 0.4 s of configs/paper_fig.toml with both windows and both fault onsets inside.
SHORT_FIG = {
    "simulation.duration": 0.4,
    "metrics.healthy_window": [0.05, 0.15],
    "metrics.faulty_window": [0.3, 0.4],
    "metrics.transient_window": 0.05,
    "controller.detection_ignore_until": 0.05,
    "faults": [{"actuator": "hip_cylinder", "onset": 0.15, "final": 1.5e-9},
               {"actuator": "knee_cylinder", "onset": 0.25, "final": 0.7e-9}],
}

LEG_CONTACT = Path(__file__).parent.parent / "configs" / "leg_contact.toml"
# 0.2 s of configs/leg_contact.toml (the foot on the floor from the start), no fault.
SHORT_CONTACT = {
    "simulation.duration": 0.2,
    "metrics.healthy_window": [0.05, 0.1],
    "metrics.faulty_window": [0.1, 0.2],
    "metrics.transient_window": 0.05,
    "faults": [],
}

# One entry of every registered fault type on the leg of PAPER_FIG, a step at 0.2 s (inside
# SHORT_FIG, after its healthy window). A new type needs an entry here: the tests of compare, of
# the paper's scenario, of the fault units and of the record's fault columns use each.
_TARGETS = {
    "internal_leakage": {"actuator": "hip_cylinder", "magnitude": 1.5e-9},
    "external_leakage": {"actuator": "knee_cylinder", "chamber": "both", "magnitude": 4e-10},
    "supply_pressure_drop": {"supply": "main", "magnitude": 2e6},
    "valve_gain_loss": {"actuator": "hip_cylinder", "magnitude": 0.8},
    "valve_bias": {"actuator": "knee_cylinder", "magnitude": 0.05},
    "pump_wear": {"supply": "main", "magnitude": 0.8},
    "relief_stuck_open": {"supply": "main", "magnitude": 0.02},
    "position_sensor": {"joint": "hip_fe", "mode": "bias", "magnitude": 0.004},
    "pressure_sensor": {"actuator": "knee_cylinder", "chamber": "cap", "mode": "gain",
                        "magnitude": 0.1},
    "supply_sensor": {"actuator": "knee_cylinder", "mode": "bias", "magnitude": 5e5},
}
#: Fault types whose example needs a robot other than the paper's leg, and that robot.
EXAMPLE_ROBOT = {"supply_sensor": str(SENSED_LEG)}
FAULT_EXAMPLES = {name: {"type": name, "profile": "step", "onset": 0.2, **entry}
                  for name, entry in _TARGETS.items()}
# The supply model the supply faults need (configs/supply_limited.toml's): add it to a scenario
# with one of SUPPLY_FAULT_TYPES.
PUMP_SUPPLY = {"supply.model": "pump", "supply.pump_displacement": 1.5915e-7,
               "supply.pump_speed": 157.08, "supply.relief_pressure": 15.5e6,
               "supply.relief_gain": 5.0e-11, "supply.accumulator_volume": 7.5e-5,
               "supply.accumulator_precharge": 10.0e6, "supply.line_volume": 1.0e-4}
SUPPLY_FAULT_TYPES = ("pump_wear", "relief_stuck_open")


def toml_value(value) -> str:
    """`value` (bool, number, string, list or dict) as a TOML inline value."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return repr(value)


def cli_overrides(overrides: dict) -> list[str]:
    """Overrides (dotted key -> value) as the command line's ``--set KEY=VALUE`` arguments."""
    return [arg for key, value in overrides.items()
            for arg in ("--set", f"{key}={toml_value(value)}")]


def planar3_each_scenario(paper_config_path, duration=0.3):
    """planar3_each (joint 2 driven by two cylinders, a valve each), a leakage fault halfway."""
    urdf = paper_config_path.parent.parent / "tests" / "robots" / "planar3_each.urdf"
    return build_scenario(load_config(paper_config_path, {
        "robot.urdf": str(urdf), "simulation.duration": duration,
        "simulation.record_period": 2e-4, "simulation.initial_velocity": "rest",
        "reference.offset": [0.0, 1.0, 0.0], "reference.amplitude": [0.05, 0.05, 0.05],
        "reference.period": [1.5, 1.5, 1.5],
        "disturbances.matched.amplitudes": [0.0], "disturbances.matched.periods": [1.0],
        "metrics.healthy_window": [0.0, duration / 2],
        "metrics.faulty_window": [duration / 2, duration],
        "metrics.transient_window": duration / 6,
        "controller.detection_ignore_until": duration / 6,
        "faults": [{"actuator": "cylinder2a", "profile": "step", "onset": duration / 2,
                    "final": 1e-9}],
    }))
