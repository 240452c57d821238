"""The three-phase targets of a controller beyond the paper (issue 11), checked like orderings.

Input is ``{controller name: RunMetrics}`` holding the candidate and the paper's three
controllers. Per joint (and per metric of Tables 3-6, or per fault onset):

* T1, healthy window: the candidate within ``HEALTHY_TOLERANCE`` (5 %) of BC2, i.e.
  ``candidate <= 1.05 bc2`` (being better than BC2 is not a failure);
* T2, faulty window: the candidate at least as good as the better of proposed and BCA,
  ``candidate <= min(proposed, bca)``;
* T3, transient (``metrics.transient_window`` after each onset): the candidate's peak |e| no
  larger than BC2's, ``candidate <= bc2``.

Each check is one `OrderingCheck` (claim, measured values, passed), so the report prints the
targets beside the paper's orderings.
"""

from __future__ import annotations

from collections.abc import Mapping

from hydftc.analysis.metrics import METRICS, RunMetrics
from hydftc.analysis.report import OrderingCheck, joint_count
from hydftc.controllers.names import BC2, BCA, PROPOSED

#: T1: the candidate's healthy metrics may exceed BC2's by this fraction [-] (issue 11: 5 %).
HEALTHY_TOLERANCE = 0.05


def healthy_checks(results: Mapping[str, RunMetrics], candidate: str) -> list[OrderingCheck]:
    """T1 per metric and joint."""
    checks = []
    pct = f"{HEALTHY_TOLERANCE * 100:g}%"
    for metric in METRICS:
        for joint in range(joint_count(results)):
            new, ref = (results[n].value(metric, "healthy", joint) for n in (candidate, BC2))
            checks.append(OrderingCheck(
                f"T1 healthy {metric} joint {joint + 1}: {candidate} within {pct} of bc2",
                {candidate: new, BC2: ref}, new <= (1.0 + HEALTHY_TOLERANCE) * ref,
            ))
    return checks


def faulty_checks(results: Mapping[str, RunMetrics], candidate: str) -> list[OrderingCheck]:
    """T2 per metric and joint."""
    checks = []
    for metric in METRICS:
        for joint in range(joint_count(results)):
            new, p, a = (results[n].value(metric, "faulty", joint)
                         for n in (candidate, PROPOSED, BCA))
            checks.append(OrderingCheck(
                f"T2 faulty {metric} joint {joint + 1}: {candidate} <= min(proposed, bca)",
                {candidate: new, PROPOSED: p, BCA: a}, new <= min(p, a),
            ))
    return checks


def transient_checks(results: Mapping[str, RunMetrics], candidate: str) -> list[OrderingCheck]:
    """T3 per fault onset and joint (an onset whose window holds no sample is skipped)."""
    checks = []
    reference = {t.actuator: t for t in results[BC2].faults.transient}
    for mine in results[candidate].faults.transient:
        theirs = reference[mine.actuator]
        for joint, (new, ref) in enumerate(zip(mine.peaks, theirs.peaks, strict=True)):
            if new is None or ref is None:
                continue
            checks.append(OrderingCheck(
                f"T3 transient peak after {mine.actuator} onset ({mine.onset:g} s) joint "
                f"{joint + 1}: {candidate} <= bc2",
                {candidate: new, BC2: ref}, new <= ref,
            ))
    return checks


def check_targets(results: Mapping[str, RunMetrics], candidate: str) -> list[OrderingCheck]:
    """T1, T2 and T3 of `candidate` against proposed, bc2 and bca (all must be in `results`).

    Raises:
        KeyError: If a controller is missing from `results`.
    """
    missing = [n for n in (candidate, PROPOSED, BC2, BCA) if n not in results]
    if missing:
        raise KeyError(f"target checks need {', '.join(missing)} in the results")
    return (healthy_checks(results, candidate) + faulty_checks(results, candidate)
            + transient_checks(results, candidate))


__all__ = ["HEALTHY_TOLERANCE", "check_targets", "faulty_checks", "healthy_checks",
           "transient_checks"]
