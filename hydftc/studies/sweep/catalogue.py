"""The fault-catalogue report: what each controller and the leakage detector make of each fault.

Reads the results table of a sweep over fault types (`hydftc.studies.sweep.results`, columns
``fault_*``) and writes Markdown tables: the outcome of every fault case per controller, tracking
before and after the onset, and the confusion table of fault type against the alarms raised.
"""

from __future__ import annotations

import pandas as pd

from hydftc.analysis.metrics import VERDICTS
from hydftc.controllers.names import CANDIDATE, PAPER_CONTROLLERS, PROPOSED

#: Confusion-table columns: where the leakage detector raised its alarm after the onset.
ALARM_COLUMNS = ("alarm on the faulty actuator", "alarm on another actuator only",
                 "alarm (joint sensor or supply fault)", "no alarm")


def is_catalogue(df: pd.DataFrame) -> bool:
    """Whether the table holds faults of more than the paper's type (a catalogue study)."""
    if "fault_type" not in df:
        return False
    return bool(set(df["fault_type"].dropna()) - {"none", "internal_leakage"})


def case_label(row: pd.Series) -> str:
    """A run's fault case: "type mode, target size" ("no fault" for none or size 0)."""
    if row["fault_type"] == "none" or (row["fault_magnitude"] == 0.0
                                       and row.get("fault_mode") != "stuck"):
        return "no fault"
    mode = row.get("fault_mode")
    mode = f" {mode}" if isinstance(mode, str) else ""
    size = "" if mode == " stuck" else f" {row['fault_magnitude']:.4g}"
    return f"{row['fault_type']}{mode}, {row['fault_target']}{size}"


def _ordered_controllers(df: pd.DataFrame) -> list[str]:
    paper = [c for c in PAPER_CONTROLLERS if c in set(df["controller"])]
    return paper + sorted(set(df["controller"]) - set(paper))


def _cell(row: pd.Series) -> str:
    verdict = row["fault_verdict"]
    if verdict in (None, "not_reached") or pd.isna(verdict):
        return str(verdict)
    delay = row["fault_alarm_delay"]
    alarm = f", {row['fault_alarms']} +{delay:.2f} s" if pd.notna(delay) else ""
    return f"{verdict}{alarm}"


def _case_table(df: pd.DataFrame, columns_of) -> pd.DataFrame:
    """A table with one row per fault case of the finished runs.

    `columns_of(controller, runs)` gives a controller's columns: name -> Series by case.
    """
    ok = df[df["status"] == "ok"].copy()
    ok["case"] = ok.apply(case_label, axis=1)
    columns = {}
    for ctrl in _ordered_controllers(ok):
        columns.update(columns_of(ctrl, ok[ok["controller"] == ctrl].set_index("case")))
    table = pd.DataFrame(columns)
    table.index.name = "fault case"
    return table


def outcome_table(df: pd.DataFrame, joints: list[str]) -> pd.DataFrame:
    """Rows: fault case; columns: per controller, the verdict and the peak |e| per joint [deg]."""

    def columns_of(ctrl: str, part: pd.DataFrame) -> dict:
        out = {f"{ctrl}: detector": part.apply(_cell, axis=1)}
        for joint in joints:
            out[f"{ctrl}: peak {joint} [deg]"] = part[f"fault_peak_{joint}"].map(
                lambda v: "-" if pd.isna(v) else f"{v:.3f}")
        return out

    return _case_table(df, columns_of)


def tracking_table(df: pd.DataFrame, joints: list[str]) -> pd.DataFrame:
    """Rows: fault case; columns: per controller and joint, RMSE before -> after onset [deg]."""

    def columns_of(ctrl: str, part: pd.DataFrame) -> dict:
        return {f"{ctrl} {joint}": part[f"healthy_{joint}_rmse"].map("{:.3f}".format) + " -> "
                + part[f"faulty_{joint}_rmse"].map("{:.3f}".format) for joint in joints}

    return _case_table(df, columns_of)


def _alarm_column(row: pd.Series, actuators: set[str]) -> str:
    alarms = row["fault_alarms"]
    if not isinstance(alarms, str) or alarms == "none":
        return ALARM_COLUMNS[3]
    own = str(row["fault_target"]).split(" ")[0]
    if own not in actuators:  # a joint's position sensor, a supply: no single actuator
        return ALARM_COLUMNS[2]
    return ALARM_COLUMNS[0] if own in alarms.split(", ") else ALARM_COLUMNS[1]


def confusion_table(df: pd.DataFrame, controller: str) -> pd.DataFrame:
    """Counts of runs of `controller`: fault type (rows) against where the alarm came (columns).

    Only the verdicts that need an alarm event count (a controller whose switch is always on,
    BCA, raises none); "not reached" faults are left out.
    """
    ok = df[(df["status"] == "ok") & (df["controller"] == controller)
            & (df["fault_type"] != "none") & (df["fault_verdict"] != "not_reached")].copy()
    ok = ok[ok.apply(case_label, axis=1) != "no fault"]
    actuators = {c.removeprefix("detection_status_") for c in df.columns
                 if c.startswith("detection_status_")}
    ok["alarm"] = ok.apply(_alarm_column, axis=1, actuators=actuators)
    table = pd.crosstab(ok["fault_type"], ok["alarm"]).reindex(columns=ALARM_COLUMNS,
                                                               fill_value=0)
    table.index.name = "fault type"
    table.columns.name = None
    return table


def verdict_counts(df: pd.DataFrame) -> pd.DataFrame:
    """Counts of each verdict per controller (rows) over the study's faults."""
    ok = df[(df["status"] == "ok") & (df["fault_type"] != "none")]
    table = pd.crosstab(ok["controller"], ok["fault_verdict"]).reindex(
        index=_ordered_controllers(ok), columns=[v for v in VERDICTS
                                                 if v in set(ok["fault_verdict"])], fill_value=0)
    table.index.name = "controller"
    table.columns.name = None
    return table


def catalogue_markdown(df: pd.DataFrame, joints: list[str], markdown_table) -> str:
    """The catalogue section of the sweep report (`markdown_table` formats a DataFrame)."""
    lines = [
        "## Fault catalogue: what the detector and the controllers make of each fault", "",
        "Each case is one fault at its onset (`fault_onset`); the leakage detector (26) is meant "
        "for internal leakage only, so an alarm raised by any other type is a misdiagnosis "
        "(verdicts in `hydftc/analysis/metrics.py`). Peaks: max |e| over the transient window "
        "after the "
        "onset. An alarm's delay is counted from the onset.", "",
        "### Detector verdicts per controller", "", markdown_table(verdict_counts(df)), "",
    ]
    # only controllers whose detector switches: bc2 never reconfigures, bca always has
    for ctrl in (PROPOSED, CANDIDATE):
        if ctrl in set(df["controller"]):
            lines += [f"### Confusion table, `{ctrl}` (runs)", "",
                      markdown_table(confusion_table(df, ctrl)), ""]
    lines += ["### Outcome of every fault case", "", markdown_table(outcome_table(df, joints)),
              "", "### Tracking RMSE before -> after the onset [deg] (healthy -> faulty window)",
              "", markdown_table(tracking_table(df, joints)), ""]
    return "\n".join(lines)
