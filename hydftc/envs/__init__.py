"""Gymnasium environments: the closed loop with a policy in the controller's place.

Owns `HydraulicManipulatorEnv` (any robot and config `hydftc run` takes), the episodes' fault
draws from the catalogue, and their registration with Gymnasium (`ENV_ID`, registered when
this package is imported). Needs the ``gym`` extra (``pip install hydftc[gym]``). May import the
layers up to `results`; only `studies` and `cli` sit above it.
"""

import gymnasium

from hydftc.envs.faults import DEFAULT_SIZES, FaultDraw, draw_faults
from hydftc.envs.manipulator import (
    EnvState,
    HydraulicManipulatorEnv,
    RewardHook,
    Transition,
    controller_samples,
    tracking_reward,
)

#: The id of `HydraulicManipulatorEnv` for `gymnasium.make` and `gymnasium.make_vec`.
ENV_ID = "hydftc/HydraulicManipulator-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="hydftc.envs.manipulator:HydraulicManipulatorEnv")

__all__ = [
    "DEFAULT_SIZES",
    "ENV_ID",
    "EnvState",
    "FaultDraw",
    "HydraulicManipulatorEnv",
    "RewardHook",
    "Transition",
    "controller_samples",
    "draw_faults",
    "tracking_reward",
]
