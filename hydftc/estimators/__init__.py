"""Estimators of the active FTC.

Levant differentiator, extended-state observers (19) and (21), leakage identifier (22)-(24) and
fault detector (26).

Every component is a validated parameter `NamedTuple` built once by a factory, a state in
preallocated arrays, and a ``numba.njit`` step that updates the state in place. They know nothing
of the robot model: the controller computes their model-dependent inputs.

May import `core` and `compiler`: an estimator knows nothing of the model, the plant or its truth.
"""

from hydftc.estimators.extended_state_observer import (
    EsoParams,
    eso_state,
    eso_step,
    make_eso,
    make_matched_observer,
    make_mismatched_observer,
)
from hydftc.estimators.fault_detector import (
    DetectorParams,
    DetectorState,
    detector_state,
    detector_step,
    make_detector,
)
from hydftc.estimators.leakage_identifier import (
    IdentifierParams,
    identifier_state,
    identifier_step,
    make_identifier,
)
from hydftc.estimators.levant import (
    LevantParams,
    levant_accuracy_bound,
    levant_state,
    levant_step,
    make_levant,
)

__all__ = [
    "DetectorParams",
    "DetectorState",
    "EsoParams",
    "IdentifierParams",
    "LevantParams",
    "detector_state",
    "detector_step",
    "eso_state",
    "eso_step",
    "identifier_state",
    "identifier_step",
    "levant_accuracy_bound",
    "levant_state",
    "levant_step",
    "make_detector",
    "make_eso",
    "make_identifier",
    "make_levant",
    "make_matched_observer",
    "make_mismatched_observer",
]
