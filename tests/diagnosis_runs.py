"""Short runs of the HyQ leg for the diagnoser tests (importable: pytest puts tests/ on sys.path).

Each is ``DURATION`` of configs/paper_tables.toml recorded at every controller sample, the
paper's matched disturbances off (the diagnosers' model does not know them), the paper's
end-effector force as the known load.
"""

from functools import cache
from pathlib import Path

from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

PAPER_TABLES = Path(__file__).parent.parent / "configs" / "paper_tables.toml"
DURATION = 0.9  # [s]
ONSET = 0.4  # [s]
#: The stated noise model (standard deviations) [rad], [Pa].
POSITION_NOISE, PRESSURE_NOISE = 1.0e-4, 2.0e4
#: The paper's load, known to the diagnoser: F (1 - exp(-t)) [N], [1/s].
LOAD = {"load_force": [10.0, 0.0, -20.0], "load_rate": 1.0}
#: A residual_bank short enough for these runs.
#: (The closed loop and the filter settle in the first 0.15 s: decisions start after it.)
SHORT_BANK = {**LOAD, "start": 0.2, "window": 0.2, "step": 0.05, "confirm_windows": 2}


@cache
def short_run(fault: tuple = (), noise: bool = False, seed: int = 0, urdf: str = "",
              faults: tuple = ()):
    """`SimulationOutput` of a short run with one fault (a tuple of (key, value) pairs).

    `urdf`: another robot file (default: the config's leg); `faults`: more fault tuples.
    """
    overrides = {
        "simulation.duration": DURATION, "simulation.record_period": 2.0e-4,
        "faults": [dict(f) for f in ((fault,) if fault else ()) + faults],
        "noise.position_std": POSITION_NOISE if noise else 0.0,
        "noise.pressure_std": PRESSURE_NOISE if noise else 0.0, "noise.seed": seed,
        "metrics.healthy_window": [0.05, ONSET], "metrics.faulty_window": [ONSET, DURATION],
        "controller.detection_ignore_until": 0.05,
        "disturbances.matched.amplitudes": [0.0, 0.0],
    }
    if urdf:
        overrides["robot.urdf"] = urdf
    config = load_config(PAPER_TABLES, overrides)
    return run_closed_loop(build_scenario(config), "proposed")


def leak(size: float = 1.5e-9, actuator: str = "knee_cylinder") -> tuple:
    """A step internal leakage at ONSET."""
    return (("type", "internal_leakage"), ("actuator", actuator), ("onset", ONSET),
            ("magnitude", size), ("profile", "step"))
