"""Short scenarios shared by test modules (importable: pytest puts tests/ on sys.path)."""

from pathlib import Path

PAPER_FIG = Path(__file__).parent.parent / "configs" / "paper_fig.toml"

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
