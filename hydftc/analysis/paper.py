"""The paper's published tracking metrics, as data.

Source: Section V.C, "Simulation results", of the paper this project reproduces (active FTC of
internal leakage faults in an n-DOF electrohydraulic manipulator, 2-DOF HyQ leg model):

* TABLE 3. Maximum of the tracking errors.
* TABLE 4. Average of the tracking errors.
* TABLE 5. Standard deviation of the tracking errors.
* TABLE 6. RMSE of the tracking errors.

Each table gives, in degrees, joints 1 and 2 of the "Proposed control", "BC2" and "BCA" over the
healthy steady state (10 s to 40 s) and the simultaneous-fault steady state (70 s to 100 s) of a
100 s run with leakage faults on cylinder 1 at 40 s and cylinder 2 at 60 s. The values below are
copied exactly as printed.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hydftc.controllers.names import BC2, BCA, PAPER_CONTROLLERS, PROPOSED
from hydftc.faults import upgraded_entry

#: Table number of each metric.
TABLE_NUMBERS = {"max": 3, "mean": 4, "std": 5, "rmse": 6}
#: Table titles as printed.
TABLE_TITLES = {
    "max": "Maximum of the tracking errors",
    "mean": "Average of the tracking errors",
    "std": "Standard deviation of the tracking errors",
    "rmse": "RMSE of the tracking errors",
}
#: Controllers of the tables, in row order (registry names).
CONTROLLERS = PAPER_CONTROLLERS

#: metric -> controller -> window -> (joint 1, joint 2) [deg].
TABLES: dict[str, dict[str, dict[str, tuple[float, float]]]] = {
    "max": {  # Table 3
        PROPOSED: {"healthy": (0.2383, 0.3759), "faulty": (0.3877, 0.6513)},
        BC2: {"healthy": (0.2382, 0.3757), "faulty": (0.6270, 1.8136)},
        BCA: {"healthy": (0.3694, 0.5921), "faulty": (0.3876, 0.6515)},
    },
    "mean": {  # Table 4
        PROPOSED: {"healthy": (0.1343, 0.1948), "faulty": (0.1555, 0.2517)},
        BC2: {"healthy": (0.1342, 0.1954), "faulty": (0.2263, 0.5358)},
        BCA: {"healthy": (0.1453, 0.2455), "faulty": (0.1555, 0.2516)},
    },
    "std": {  # Table 5
        PROPOSED: {"healthy": (0.0646, 0.1002), "faulty": (0.0945, 0.1752)},
        BC2: {"healthy": (0.0646, 0.1004), "faulty": (0.1191, 0.5014)},
        BCA: {"healthy": (0.0938, 0.1580), "faulty": (0.0945, 0.1752)},
    },
    "rmse": {  # Table 6
        PROPOSED: {"healthy": (0.1490, 0.2191), "faulty": (0.1820, 0.3066)},
        BC2: {"healthy": (0.1490, 0.2196), "faulty": (0.2557, 0.7338)},
        BCA: {"healthy": (0.1729, 0.2920), "faulty": (0.1820, 0.3066)},
    },
}

#: The scenario of Tables 3-6 (Section V.C).
DURATION = 100.0  # [s]
HEALTHY_WINDOW = (10.0, 40.0)  # [s]
FAULTY_WINDOW = (70.0, 100.0)  # [s]
FAULT_ONSETS = {"hip_cylinder": 40.0, "knee_cylinder": 60.0}  # [s]
PAPER_FAULT_TYPE = "internal_leakage"  # the only fault of the paper (its eq. 7)


def paper_value(metric: str, controller: str, window: str, joint: int) -> float | None:
    """The published value of one cell [deg], None if the paper has none.

    Args:
        metric: "max", "mean", "std" or "rmse".
        controller: Registry name ("proposed", "bc2", "bca").
        window: "healthy" or "faulty".
        joint: 0-based joint index.
    """
    values = TABLES.get(metric, {}).get(controller, {}).get(window)
    if values is None or not 0 <= joint < len(values):
        return None
    return values[joint]


def is_paper_scenario(config: Mapping[str, Any]) -> bool:
    """Whether a resolved config has the duration, windows and faults of Tables 3-6.

    The faults are the paper's if they are internal leakage faults, one per cylinder of
    `FAULT_ONSETS` at its onset; any other fault (a sensor fault, a second leakage fault on a
    cylinder) makes a scenario the paper's tables do not describe.
    """
    m = config["metrics"]
    faults = [upgraded_entry(f) for f in config["faults"]]
    onsets = sorted((str(f.get("actuator")), float(f["onset"])) for f in faults)
    return (
        config["simulation"]["duration"] == DURATION
        and tuple(m["healthy_window"]) == HEALTHY_WINDOW
        and tuple(m["faulty_window"]) == FAULTY_WINDOW
        and all(f["type"] == PAPER_FAULT_TYPE for f in faults)
        and onsets == sorted(FAULT_ONSETS.items())
    )
