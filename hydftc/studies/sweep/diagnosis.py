"""The diagnosers of a study, run offline on each finished run's recorded measurements.

A study may name diagnosers (``[study.diagnosers]``, a table of registered names to their
parameters). After each run, `diagnose_run` builds every named diagnoser for the run's robot,
feeds it the run's measurements only (`hydftc.analysis.diagnosis.measurements_of`: what the
controller saw), and scores its alarms against the run's first fault
(`hydftc.analysis.diagnosis.score`; the scoring, not the diagnoser, reads the fault). The result
is stored in the run file under ``metrics["diagnosis"][name]`` and becomes the table's
``diagnosis_<name>_*`` columns (`hydftc.studies.sweep.results`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from hydftc.analysis.diagnosis import fault_truth, measurements_of, score
from hydftc.core.errors import ConfigError, HydftcError, RegistryError
from hydftc.diagnosers import registry
from hydftc.diagnosers.base import check_parameters
from hydftc.faults import upgraded_entry
from hydftc.model.robot import Robot
from hydftc.simulation.trace import Trace

#: The score fields kept per diagnoser and run (`hydftc.analysis.diagnosis.Score`).
SCORE_FIELDS = ("diagnosed", "correct", "detection_delay", "isolation_delay", "magnitude",
                "true_magnitude", "false_alarms", "final")
#: Alarms kept per diagnoser and run in the run file (the first ones).
MAX_ALARMS = 20


def check_diagnosers(where: str, table: Any) -> dict[str, dict[str, Any]]:
    """A study's ``diagnosers`` table: registered names, parameters valid for each.

    Raises:
        ConfigError: One line naming `where`: not a table, a name the registry does not know
            (listing the known ones), or a parameter the diagnoser does not take or accept.
    """
    if not isinstance(table, Mapping) or not all(isinstance(v, Mapping) for v in table.values()):
        raise ConfigError(f"{where} must be a table of diagnoser names to parameter tables, "
                          "e.g. residual_bank = { load_rate = 1.0 }; diagnosers: "
                          f"{', '.join(registry.names())}")
    out = {}
    for name, params in table.items():
        try:
            cls = registry.get(name)
        except RegistryError as err:
            raise ConfigError(f"{where}: {err}") from None
        check_parameters(f"{where}.{name}", cls.parameters, params)
        out[str(name)] = dict(params)
    return out


def diagnose_run(trace: Trace, robot: Robot, config: Mapping[str, Any],
                 diagnosers: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Each diagnoser's alarms on the run and their score against its first fault.

    A diagnoser that fails on the run gives ``{"error": message}`` for it (the run stays ok).
    """
    faults = [upgraded_entry(f) for f in config.get("faults", [])]
    truth = fault_truth(faults[0] if faults and _acts(faults[0]) else None)
    out: dict[str, dict[str, Any]] = {}
    for name, params in diagnosers.items():
        try:
            diagnoser = registry.make(name, robot, **params)
            alarms = diagnoser.diagnose(measurements_of(trace))
        except HydftcError as err:
            out[name] = {"error": str(err)}
            continue
        window = float(diagnoser.params.get("window", 0.0))
        s = score(alarms, truth, trace, window)
        out[name] = {
            **{k: _plain(getattr(s, k)) for k in SCORE_FIELDS},
            "alarms": [{"time": a.time, "type": a.fault_type, "location": a.location,
                        "mode": a.mode, "magnitude": _plain(a.magnitude)}
                       for a in alarms[:MAX_ALARMS]],
        }
    return out


def _acts(entry: Mapping[str, Any]) -> bool:
    """Whether a fault entry acts (a size-0 fault is a healthy run; a stuck sensor acts)."""
    return entry.get("mode") == "stuck" or float(entry.get("magnitude") or 0.0) != 0.0


def _plain(value: Any) -> Any:
    """A JSON-ready value (NaN as None)."""
    if isinstance(value, float) and math.isnan(value):
        return None
    return value
