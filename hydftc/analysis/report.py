"""Our metrics against the paper's Tables 3-6: terminal tables, ordering checks, reproduction.md.

Input everywhere is ``{controller name: RunMetrics}``. Each table cell reads
``ours  (reference, ours/reference)``; the reference is the paper's value (`hydftc.analysis.paper`)
or,
for sensitivity experiments, the baseline run's value.

The orderings checked are the paper's claims of Section V.C, per metric and joint:

* healthy window: proposed equals BC2 within `tolerance`; proposed and BC2 both beat BCA;
* faulty window: proposed equals BCA within `tolerance`; proposed and BCA both beat BC2.

"Equals within 5 %" means ``|a - b| <= 0.05 |b|`` with b the second controller; "beat" means a
value smaller by more than `BEAT_MARGIN` (1 %) of the beaten one, so that a tie (e.g. a
maximum set by a transient common to all controllers) is not counted as a win. The paper's
smallest winning gap is 7.6 % (Table 4, healthy joint 1).
"""

from __future__ import annotations

import datetime
from collections.abc import Callable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from hydftc.analysis.metrics import METRICS, WINDOWS, RunMetrics
from hydftc.analysis.paper import TABLE_NUMBERS, TABLE_TITLES, is_paper_scenario, paper_value
from hydftc.controllers.names import BC2, BCA, PROPOSED
from hydftc.faults import parse_faults

#: Tolerance of the paper's "equal" claims [-].
EQUAL_TOLERANCE = 0.05
#: A controller "beats" another only if smaller by more than this fraction of its value [-].
BEAT_MARGIN = 0.01
#: Cells whose ratio ours/paper lies outside [1/FACTOR, FACTOR] are deviations [-].
DEVIATION_FACTOR = 2.0
#: (window, equal pair a, equal pair b, the controller both must beat), Section V.C.
CLAIMS = (
    ("healthy", PROPOSED, BC2, BCA),
    ("faulty", PROPOSED, BCA, BC2),
)


Reference = Callable[[str, str, str, int], "float | None"]
Results = Mapping[str, RunMetrics]


class Cell(NamedTuple):
    """One table cell compared with a reference value.

    Attributes:
        controller: Controller name.
        metric: "max", "mean", "std" or "rmse".
        window: "healthy" or "faulty".
        joint: 0-based joint index.
        ours: Our value [deg].
        reference: The reference (paper) value [deg].
        ratio: ours / reference [-].
    """

    controller: str
    metric: str
    window: str
    joint: int
    ours: float
    reference: float
    ratio: float

    def label(self) -> str:
        """E.g. "bc2 rmse faulty joint 2"."""
        return f"{self.controller} {self.metric} {self.window} joint {self.joint + 1}"


class OrderingCheck(NamedTuple):
    """One of the paper's ordering claims, checked on our metrics.

    Attributes:
        claim: The claim, e.g. "healthy rmse joint 1: proposed = bc2 within 5%".
        measured: Controller name -> measured value [deg].
        passed: Whether our values satisfy it.
    """

    claim: str
    measured: dict[str, float]
    passed: bool

    def to_dict(self) -> dict[str, Any]:
        """{"claim", "measured", "passed"}."""
        return {"claim": self.claim, "measured": dict(self.measured), "passed": self.passed}


# --------------------------------------------------------------------------- data
def joint_count(results: Results) -> int:
    """Number of joints of the runs (the largest, if they differ)."""
    return max((len(m.healthy) for m in results.values()), default=0)


def cells(results: Results, reference: Reference = paper_value) -> list[Cell]:
    """Every cell of `results` that has a reference value, in table order."""
    out = []
    for metric in METRICS:
        for name, m in results.items():
            for window in WINDOWS:
                for joint, stats in enumerate(m.window(window)):
                    ref = reference(metric, name, window, joint)
                    if ref:
                        ours = getattr(stats, metric)
                        out.append(Cell(name, metric, window, joint, ours, ref, ours / ref))
    return out


def ratio_range(compared: Sequence[Cell]) -> tuple[float, float] | None:
    """(smallest, largest) ours/reference ratio, None without cells."""
    if not compared:
        return None
    ratios = [c.ratio for c in compared]
    return min(ratios), max(ratios)


def deviations(compared: Sequence[Cell], factor: float = DEVIATION_FACTOR) -> list[Cell]:
    """The cells whose ratio lies outside [1/factor, factor]."""
    return [c for c in compared if not 1.0 / factor <= c.ratio <= factor]


def check_orderings(results: Results, tolerance: float = EQUAL_TOLERANCE) -> list[OrderingCheck]:
    """The paper's orderings, one check per window x metric x joint x claim.

    Claims whose controllers are not all in `results` are skipped.
    """
    checks = []
    pct = f"{tolerance * 100:g}%"
    for window, a, b, worse in CLAIMS:
        if not all(name in results for name in (a, b, worse)):
            continue
        for metric in METRICS:
            for joint in range(joint_count(results)):
                va, vb, vw = (results[n].value(metric, window, joint) for n in (a, b, worse))
                where = f"{window} {metric} joint {joint + 1}"
                checks.append(OrderingCheck(
                    f"{where}: {a} = {b} within {pct}", {a: va, b: vb},
                    abs(va - vb) <= tolerance * abs(vb),
                ))
                checks.append(OrderingCheck(
                    f"{where}: {a} and {b} beat {worse}", {a: va, b: vb, worse: vw},
                    max(va, vb) < (1.0 - BEAT_MARGIN) * vw,
                ))
    return checks


# --------------------------------------------------------------------------- tables
def _fmt(value: float | None, spec: str = ".4f") -> str:
    return "-" if value is None else format(value, spec)


def metric_rows(
    metric: str, results: Results, reference: Reference | None = paper_value
) -> tuple[list[str], list[list[str]]]:
    """Header and rows of one metric's table: rows = controllers, columns = joint x window."""
    n = joint_count(results)
    header = ["controller"] + [f"joint {j + 1} {w}" for j in range(n) for w in WINDOWS]
    rows = []
    for name, m in results.items():
        row = [name]
        for j in range(n):
            for w in WINDOWS:
                ours = m.value(metric, w, j)
                ref = reference(metric, name, w, j) if reference else None
                cell = f"{ours:.4f}"
                if ref:
                    cell += f"  ({ref:.4f}, {ours / ref:.2f})"
                row.append(cell)
        rows.append(row)
    return header, rows


def fault_rows(results: Results) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the fault-tolerance figures: one row per controller x actuator."""
    n = joint_count(results)
    header = ["controller", "actuator", "onset [s]", "detected [s]", "delay [s]", "status",
              "C_t err rel", "C_t mean err rel"]
    header += [f"peak joint {j + 1} [deg]" for j in range(n)]
    rows = []
    for name, m in results.items():
        f = m.faults
        peaks = {t.actuator: t.peaks for t in f.transient}
        for det, ident in zip(f.detection, f.identification, strict=True):
            row = [name, det.actuator, _fmt(det.onset, "g"), _fmt(det.detection_time, ".3f"),
                   _fmt(det.delay, ".3f"), det.status.replace("_", " "),
                   _fmt(ident.relative if ident else None, ".3f"),
                   _fmt(ident.mean_relative if ident else None, "+.3f")]
            row += [_fmt(p) for p in peaks.get(det.actuator, (None,) * n)]
            rows.append(row)
    return header, rows


def transient_rows(results: Results) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the transient response: one row per controller x onset x joint."""
    header = ["controller", "actuator", "onset [s]", "joint", "peak [deg]", "integral [deg s]",
              "settling [s]", "bound [deg]"]
    rows = []
    for name, m in results.items():
        for t in m.transients:
            for j, jt in enumerate(t.joints):
                settle = "not settled" if jt.settling_time is None and jt.peak is not None \
                    else _fmt(jt.settling_time, ".3f")
                rows.append([name, t.actuator, _fmt(t.onset, "g"), str(j + 1), _fmt(jt.peak),
                             _fmt(jt.integral), settle, _fmt(jt.bound)])
    return header, rows


def checks_rows(checks: Sequence[OrderingCheck]) -> tuple[list[str], list[list[str]]]:
    """Header and rows of ordering or target checks, for a Markdown table."""
    return ["claim", "measured [deg]", "result"], [
        [c.claim, ", ".join(f"{k} {v:.4f}" for k, v in c.measured.items()),
         "pass" if c.passed else "**FAIL**"] for c in checks]


def text_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Columns padded to their widest entry."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
             for r in [header, *rows]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def table_title(metric: str) -> str:
    """E.g. "Table 6. RMSE of the tracking errors [deg]"."""
    return f"Table {TABLE_NUMBERS[metric]}. {TABLE_TITLES[metric]} [deg]"


# --------------------------------------------------------------------------- terminal
def tables_text(results: Results, with_paper: bool = True) -> str:
    """The four metric tables; cells "ours  (paper, ratio)" when `with_paper`."""
    reference = paper_value if with_paper else None
    legend = "cells: ours  (paper, ours/paper)" if with_paper else "cells: ours"
    parts = [legend]
    for metric in METRICS:
        parts.append(table_title(metric) + "\n" + text_table(*metric_rows(metric, results,
                                                                          reference)))
    return "\n\n".join(parts)


def outcome_rows(results: Results) -> tuple[list[str], list[list[str]]]:
    """Header and rows of what the detector made of each fault: one row per controller x fault."""
    header = ["controller", "fault", "onset [s]", "verdict", "alarms [s]", "peak |e| [deg]"]
    rows = []
    for name, m in results.items():
        for o in m.outcomes:
            alarms = ", ".join(f"{a} {t:g}" for a, t in o.alarms.items()) or "-"
            peaks = " / ".join("-" if p is None else f"{p:.3f}" for p in o.peaks)
            rows.append([name, f"{o.type} {o.target}", f"{o.onset:g}", o.verdict, alarms, peaks])
    return header, rows


def faults_text(results: Results) -> str:
    """The fault-tolerance figures and the transient response as text tables."""
    text = "Fault tolerance\n" + text_table(*fault_rows(results))
    header, rows = transient_rows(results)
    if rows:
        text += ("\n\nTransient response after each onset (settling: back within the bound, "
                 "1.5 x the healthy max)\n" + text_table(header, rows))
    return text


def orderings_text(checks: Sequence[OrderingCheck]) -> str:
    """One line per ordering check, then a pass count."""
    lines = []
    for check in checks:
        values = ", ".join(f"{k} {v:.4f}" for k, v in check.measured.items())
        lines.append(f"[{'pass' if check.passed else 'FAIL'}] {check.claim}  ({values})")
    passed = sum(c.passed for c in checks)
    lines.append(f"{passed}/{len(checks)} ordering checks pass")
    return "Orderings claimed by the paper\n" + "\n".join(lines)


def ratio_text(compared: Sequence[Cell], factor: float = DEVIATION_FACTOR) -> str:
    """The ratio range and the cells outside a factor `factor`."""
    span = ratio_range(compared)
    if span is None:
        return "No cell has a paper value."
    lines = [f"ours/paper over {len(compared)} cells: {span[0]:.2f} .. {span[1]:.2f}"]
    outside = deviations(compared, factor)
    lines.append(f"{len(outside)} cells outside a factor {factor:g}")
    lines += [f"  {c.label()}: {c.ours:.4f} vs {c.reference:.4f} ({c.ratio:.2f})"
              for c in outside]
    return "\n".join(lines)


def comparison_text(results: Results, with_paper: bool = True) -> str:
    """Everything for the terminal: tables, fault figures, orderings, ratio range."""
    parts = [tables_text(results, with_paper), faults_text(results)]
    if any(o.type != "internal_leakage" for m in results.values() for o in m.outcomes):
        parts.append("Fault outcomes (leakage detector)\n" + text_table(*outcome_rows(results)))
    checks = check_orderings(results)
    if checks:
        parts.append(orderings_text(checks))
    if with_paper:
        parts.append(ratio_text(cells(results)))
    return "\n\n".join(parts)


def scenario_comparison_text(config: Mapping[str, Any], results: Results) -> str:
    """`comparison_text` for the scenario `config`: the paper's values only beside its own.

    The paper's Tables 3-6 are shown (with the ratios to them) only when `config` is the paper's
    scenario (`is_paper_scenario`); on any other scenario (another robot, other windows or
    faults) the tables hold our values alone, after a one-line note saying why.
    """
    if is_paper_scenario(config):
        return comparison_text(results, with_paper=True)
    return ("note: not the paper's Tables 3-6 scenario (duration, windows or fault onsets "
            "differ): the paper's values are not shown\n\n"
            + comparison_text(results, with_paper=False))


# --------------------------------------------------------------------------- markdown
def integrator_text(sim: Mapping[str, Any]) -> str:
    """How the plant was integrated, from the resolved `[simulation]` section."""
    if sim["integrator"] == "rk4":
        return f"RK4 at {sim['plant_step']:g} s"
    return f"{sim['integrator']} with rtol {sim['rtol']:g}, atol {sim['atol']:g}"


def settings_lines(config: Mapping[str, Any]) -> list[str]:
    """The resolved config's key settings as Markdown list items."""
    sim, ctl, m = config["simulation"], config["controller"], config["metrics"]
    faults = "; ".join(f"{f.type} {f.target} {f.profile} from {f.onset:g} s to {f.magnitude:g}"
                       for f in parse_faults(config["faults"])) or "none"
    return [
        f"- duration: {sim['duration']:g} s; controller period: {sim['controller_period']:g} s; "
        f"plant: {integrator_text(sim)}; record period: {sim['record_period']:g} s",
        f"- matched disturbance interpretation: "
        f"`{config['disturbances']['matched']['interpretation']}`",
        f"- detection threshold: {ctl['detection_threshold']} N/s; ignored until "
        f"{ctl['detection_ignore_until']:g} s; hold time {ctl['detection_hold_time']:g} s",
        f"- windows: healthy {list(m['healthy_window'])} s, faulty {list(m['faulty_window'])} s, "
        f"transient {m['transient_window']:g} s after each onset",
        f"- faults: {faults}",
    ]


def _metric_sections(results: Results, reference: Reference, what: str) -> list[str]:
    parts = [f"Cells: ours ({what}, ours/{what}) [deg]."]
    for metric in METRICS:
        parts.append(f"#### {table_title(metric)}\n\n"
                     + markdown_table(*metric_rows(metric, results, reference)))
    return parts


def _deviation_lines(compared: Sequence[Cell], checks: Sequence[OrderingCheck]) -> list[str]:
    outside = deviations(compared)
    failed = [c for c in checks if not c.passed]
    lines = [f"- cell {c.label()}: ours {c.ours:.4f} deg vs paper {c.reference:.4f} deg "
             f"(ratio {c.ratio:.2f}, outside a factor {DEVIATION_FACTOR:g})" for c in outside]
    for check in failed:
        values = ", ".join(f"{k} {v:.4f}" for k, v in check.measured.items())
        lines.append(f"- ordering failed: {check.claim} ({values})")
    return lines or ["None: every cell is within a factor 2 of the paper and every ordering holds."]


def diagnosis_rows(
    results: Results, config: Mapping[str, Any], window: str = "healthy"
) -> tuple[list[str], list[list[str]]]:
    """What sets the tracking error: the mismatched observer's residual per joint.

    For residuals slower than the loop, the backstepping error dynamics give
    z1 ~ x4_tilde / (1 + k1 k2); the table puts that prediction beside the measured RMSE.
    """
    gains = config["controller"]
    header = ["controller", "joint", "x4 rms [rad/s^2]", "x4 error rms [rad/s^2]",
              "x5 rms [N/s]", "x5 error rms [N/s]", "predicted rmse [deg]", "measured rmse [deg]"]
    rows = []
    for name, metrics in results.items():
        for j, obs in enumerate(metrics.observers.get(window, ())):
            k1, k2 = (float(np.atleast_1d(gains[k])[j % np.size(gains[k])]) for k in ("k1", "k2"))
            predicted = (None if obs.mismatched_error_rms is None
                         else float(np.degrees(obs.mismatched_error_rms / (1.0 + k1 * k2))))
            rows.append([name, str(j + 1), _fmt(obs.mismatched_rms, ".1f"),
                         _fmt(obs.mismatched_error_rms, ".2f"), _fmt(obs.matched_rms, ".0f"),
                         _fmt(obs.matched_error_rms, ".0f"), _fmt(predicted),
                         _fmt(metrics.value("rmse", window, j))])
    return header, rows


def _ratio_markdown(compared: Sequence[Cell]) -> str:
    span = ratio_range(compared)
    if span is None:
        return "No cell has a paper value."
    outside = deviations(compared)
    return (f"ours/paper over the {len(compared)} cells: {span[0]:.2f} .. {span[1]:.2f}; "
            f"{len(outside)} cells outside a factor {DEVIATION_FACTOR:g} (listed under "
            "Deviations).")


def _sensitivity_section(
    sensitivity: Mapping[str, Results], baseline: Results,
    overrides: Mapping[str, Mapping[str, Any]],
) -> list[str]:
    def from_baseline(metric: str, name: str, window: str, joint: int) -> float | None:
        m = baseline.get(name)
        return None if m is None else m.value(metric, window, joint)

    parts = ["## Sensitivity"]
    for title, results in sensitivity.items():
        parts.append(f"### {title}")
        if title in overrides:
            parts.append("Overrides: " + ", ".join(
                f"`{k} = {v!r}`" for k, v in overrides[title].items()))
        checks = check_orderings(results)
        failed = [c.claim for c in checks if not c.passed]
        parts.append(f"{sum(c.passed for c in checks)}/{len(checks)} ordering checks pass"
                     + (": failed " + "; ".join(failed) + "." if failed else "."))
        parts += _metric_sections(results, from_baseline, "baseline")
        parts.append("Fault tolerance:\n\n" + markdown_table(*fault_rows(results)))
    return parts


def reproduction_markdown(
    results: Results,
    config: Mapping[str, Any],
    *,
    command: str,
    config_path: str,
    version: str,
    date: str | None = None,
    sensitivity: Mapping[str, Results] | None = None,
    sensitivity_overrides: Mapping[str, Mapping[str, Any]] | None = None,
    beyond: Beyond | None = None,
) -> str:
    """The text of docs/reproduction.md.

    Args:
        results: Controller name -> metrics of the main comparison.
        config: The resolved configuration of the main comparison.
        command: The command line that generated the document.
        config_path: The configuration file, as given.
        version: hydftc version.
        date: ISO date; today if None.
        sensitivity: Experiment title -> {controller: metrics}, each a variation of `config`.
        sensitivity_overrides: Experiment title -> the overrides it applied (shown if given).
        beyond: The section "beyond the paper", or None.
    """
    date = date or datetime.date.today().isoformat()
    compared, checks = cells(results), check_orderings(results)
    wall = ", ".join(f"{n} {_fmt(m.wall_time, '.1f')} s (x{_fmt(m.real_time_factor, '.2f')})"
                     for n, m in results.items())
    parts = [
        "# Reproduction of Tables 3-6",
        f"Generated file, do not edit: written by `{command}` from `{config_path}` with hydftc "
        f"{version} on {date}.",
        "## Settings\n\n" + "\n".join(settings_lines(config)),
        f"Wall time (real-time factor): {wall}.",
        "## Tables 3-6",
        *_metric_sections(results, paper_value, "paper"),
        "## Ratio range\n\n" + _ratio_markdown(compared),
        "## Fault tolerance\n\n" + markdown_table(*fault_rows(results)),
        "## Transient response\n\nPer onset and joint: peak |e| and integral of |e| over the "
        f"{config['metrics']['transient_window']:g} s after the onset, settling time back within "
        "the bound (1.5 times the joint's healthy maximum) before the next onset or the end.\n\n"
        + markdown_table(*transient_rows(results)),
        "## Orderings claimed by the paper\n\n" + markdown_table(*checks_rows(checks)),
        "## Deviations\n\n" + "\n".join(_deviation_lines(compared, checks))
        + "\n\nThe next section measures what sets each joint's error; docs/assumptions.md "
        "(A3) explains the cells outside a factor 2 with it.",
        "## What sets the tracking error (healthy window)\n\n"
        "RMS of the lumped disturbances x4 (mismatched, eq. 15) and x5 (matched, eq. 16), of "
        "their estimation errors, and the RMSE that the mismatched observer's residual alone "
        "predicts, z1 ~ x4_tilde / (1 + k1 k2), beside the measured one. A joint whose measured "
        "RMSE follows the prediction owes its error to the observer's lag on x4, hence to the size "
        "of x4 = -M^-1 d.\n\n" + markdown_table(*diagnosis_rows(results, config)),
    ]
    if sensitivity:
        parts += _sensitivity_section(sensitivity, results, sensitivity_overrides or {})
    if beyond:
        parts += beyond_section(beyond)
    return "\n\n".join(parts) + "\n"


class BeyondScenario(NamedTuple):
    """One scenario of the section "beyond the paper".

    Attributes:
        title: Heading, naming the config file.
        results: Controller name -> metrics (the paper's three and the candidate).
        checks: The candidate's three-phase target checks (`hydftc.analysis.targets`).
    """

    title: str
    results: Results
    checks: Sequence[OrderingCheck]


class Beyond(NamedTuple):
    """The section "beyond the paper".

    Attributes:
        intro: Opening paragraph (what the candidate is, where its design is documented).
        scenarios: One entry per scenario.
        figure: Path of the tracking-error figure relative to the document, or None.
    """

    intro: str
    scenarios: Sequence[BeyondScenario]
    figure: str | None = None


def beyond_section(beyond: Beyond) -> list[str]:
    """Markdown parts of the section "beyond the paper": per scenario, tables and targets."""
    parts = ["## Beyond the paper: reconfiguration without the transient", beyond.intro]
    for scenario in beyond.scenarios:
        passed = sum(c.passed for c in scenario.checks)
        parts += [
            f"### {scenario.title}",
            f"{passed}/{len(scenario.checks)} target checks pass.",
            *[f"#### {table_title(metric)}\n\n"
              + markdown_table(*metric_rows(metric, scenario.results, None))
              for metric in METRICS],
            "#### Transient response\n\n" + markdown_table(*transient_rows(scenario.results)),
            "#### Targets\n\n" + markdown_table(*checks_rows(scenario.checks)),
        ]
    if beyond.figure:
        parts.append(f"![Tracking errors of the four controllers]({beyond.figure})")
    return parts
