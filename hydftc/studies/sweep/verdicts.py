"""The report's diagnosis sections: what each diagnoser named, and whether a controller helps.

Reads the results table of a sweep (`hydftc.studies.sweep.results`):

* Confusion per diagnoser: the run's fault as a diagnoser names it (``fault_label``) against
  the diagnoser's first isolating verdict (``diagnosis_<name>_diagnosed``: "type location
  (mode)", "unknown" or "none"), counted over the finished runs; a healthy run is "none".
* Do no harm and help, per controller against `BC2` on the same case (the same swept values but
  the controller): the faulty-window RMSE per joint and the transient peak after the onset per
  joint, as ratios to BC2's. Do no harm: every RMSE ratio <= `HARM_RMSE` and every peak ratio
  <= `HARM_PEAK`; help (on the types `HELP_TYPES` can help): every RMSE ratio <= `HELP_RMSE`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from hydftc.controllers.names import BC2

#: Do-no-harm bounds against BC2: faulty-window RMSE, transient peak (ratios) [-].
HARM_RMSE, HARM_PEAK = 1.05, 1.1
#: Help bound against BC2: faulty-window RMSE ratio [-].
HELP_RMSE = 0.5
#: Fault types (and sensor modes) an accommodation is expected to help on.
HELP_TYPES = ("internal_leakage", "external_leakage", "supply_pressure_drop", "valve_gain_loss",
              "valve_bias", "pressure_sensor bias", "pressure_sensor gain")
#: The label of a run without an acting fault, and of no alarm.
NONE = "none"


def diagnosers(df: pd.DataFrame) -> list[str]:
    """The diagnosers the table has verdicts of (``diagnosis_<name>_diagnosed`` columns)."""
    return [c.removeprefix("diagnosis_").removesuffix("_diagnosed") for c in df.columns
            if c.startswith("diagnosis_") and c.endswith("_diagnosed")]


def confusion(df: pd.DataFrame, diagnoser: str) -> pd.DataFrame:
    """Runs per (true fault, diagnosed), the finished runs with a verdict of `diagnoser`.

    A faulty run's diagnosed is the first isolating alarm after the onset; a healthy run's is
    "none", or its last alarm if it raised any (a false alarm). Columns: true, diagnosed, runs,
    correct (`hydftc.analysis.diagnosis.Score.correct`; a healthy run: no alarm).
    """
    prefix = f"diagnosis_{diagnoser}_"
    ok = df[(df["status"] == "ok") & df[prefix + "diagnosed"].notna()]
    healthy = ok["fault_label"] == NONE
    alarmed = pd.to_numeric(ok[prefix + "false_alarms"], errors="coerce").fillna(0) > 0
    diagnosed = ok[prefix + "diagnosed"].where(~healthy, NONE).where(
        ~(healthy & alarmed), ok[prefix + "final"])
    correct = ok[prefix + "correct"].map(_true).where(~healthy, diagnosed == NONE)
    frame = pd.DataFrame({"true": ok["fault_label"], "diagnosed": diagnosed,
                          "correct": correct.astype(bool)})
    counts = frame.groupby(["true", "diagnosed"], sort=False).agg(
        runs=("correct", "size"), correct=("correct", "all")).reset_index()
    return counts.sort_values(["true", "runs"], ascending=[True, False]).reset_index(drop=True)


def _true(value: object) -> bool:
    """A table's boolean cell (CSV: "True"/"False"; parquet: bool)."""
    return value is True or value == "True" or value == 1


def diagnosis_summary(df: pd.DataFrame, diagnoser: str) -> dict[str, str]:
    """Counts of one diagnoser over the finished runs.

    Type and location right (cases met / cases), internal leakage named for another type,
    healthy runs with an alarm, runs whose diagnosis failed.
    """
    table = confusion(df, diagnoser)
    faulty, healthy = table[table["true"] != NONE], table[table["true"] == NONE]
    wrong_leak = faulty[~faulty["true"].str.startswith("internal_leakage")
                        & faulty["diagnosed"].str.startswith("internal_leakage")]
    errors = df.get(f"diagnosis_{diagnoser}_error")
    failed = int(errors.notna().sum()) if errors is not None else 0
    return {
        "type and location right": f"{int(faulty.loc[faulty['correct'], 'runs'].sum())}/"
                                   f"{int(faulty['runs'].sum())}",
        "internal leakage for another type": str(int(wrong_leak["runs"].sum())),
        "healthy runs with an alarm": f"{int(healthy.loc[~healthy['correct'], 'runs'].sum())}/"
                                      f"{int(healthy['runs'].sum())}",
        "diagnosis failed": str(failed),
    }


def _help_applies(row: pd.Series) -> bool:
    mode = row.get("fault_mode")
    key = f"{row['fault_type']} {mode}" if isinstance(mode, str) and row[
        "fault_type"].endswith("_sensor") else row["fault_type"]
    return key in HELP_TYPES


def _joints(df: pd.DataFrame) -> list[str]:
    return [c.removeprefix("faulty_").removesuffix("_rmse") for c in df.columns
            if c.startswith("faulty_joint") and c.endswith("_rmse")]


def harm_table(df: pd.DataFrame, keys: Sequence[str]) -> pd.DataFrame:
    """Per case and controller other than BC2: RMSE and peak ratios to BC2, and the verdicts.

    Args:
        df: The results table.
        keys: The swept keys other than the controller (a case is one set of their values).

    Returns:
        Columns case, controller, rmse_ratio (the largest over the joints), peak_ratio,
        no_harm (bool), help ("yes", "no" or "-" where the type is not one to help on).
        Empty when the table has no finished BC2 run.
    """
    joints = _joints(df)
    ok = df[(df["status"] == "ok") & df["fault_label"].ne(NONE)]
    keys = [k for k in keys if k in ok.columns]
    rows = []
    for _, group in ok.groupby(keys, dropna=False, sort=False) if keys else [(None, ok)]:
        base = group[group["controller"] == BC2]
        if base.empty:
            continue
        ref = base.iloc[0]
        for _, row in group[group["controller"] != BC2].iterrows():
            rmse = max((_ratio(row[f"faulty_{j}_rmse"], ref[f"faulty_{j}_rmse"])
                        for j in joints), default=np.nan)
            peak = max((_ratio(row.get(f"fault_peak_{j}"), ref.get(f"fault_peak_{j}"))
                        for j in joints), default=np.nan)
            applies = _help_applies(row)
            rows.append({
                "case": row["fault_label"], "controller": row["controller"],
                "rmse_ratio": rmse, "peak_ratio": peak,
                "no_harm": bool(rmse <= HARM_RMSE and peak <= HARM_PEAK),
                "help": ("yes" if rmse <= HELP_RMSE else "no") if applies else "-",
            })
    return pd.DataFrame(rows, columns=["case", "controller", "rmse_ratio", "peak_ratio",
                                       "no_harm", "help"])


def _ratio(value: object, reference: object) -> float:
    """The ratio value / reference; NaN where either is missing; inf for a 0 reference only."""
    v = float(value) if value is not None else np.nan  # type: ignore[arg-type]
    r = float(reference) if reference is not None else np.nan  # type: ignore[arg-type]
    if not (np.isfinite(v) and np.isfinite(r)):
        return np.nan
    return v / r if r > 0.0 else (1.0 if v == 0.0 else np.inf)


def harm_counts(table: pd.DataFrame) -> pd.DataFrame:
    """Per controller: do no harm and help as "cases met/cases"."""
    rows = {}
    for ctrl, part in table.groupby("controller", sort=False):
        helps = part[part["help"] != "-"]
        rows[ctrl] = {"do no harm": f"{int(part['no_harm'].sum())}/{len(part)}",
                      "help": f"{int((helps['help'] == 'yes').sum())}/{len(helps)}"}
    frame = pd.DataFrame.from_dict(rows, orient="index", columns=["do no harm", "help"])
    frame.index.name = "controller"
    return frame


def diagnosis_markdown(df: pd.DataFrame, keys: Sequence[str], markdown_table) -> str:
    """The report's diagnosis sections (`markdown_table` formats a DataFrame)."""
    lines = []
    names = diagnosers(df)
    if names:
        lines += ["## Diagnosis: the true fault against what each diagnoser named", "",
                  "Each diagnoser ran offline on each finished run's recorded measurements "
                  "(what the controller saw; `[study.diagnosers]`), its verdict the first alarm "
                  "that names a type after the onset (`hydftc.analysis.diagnosis.score`). "
                  "`leakage_only` is the paper's detector (26) read from the controller's "
                  "flags: every alarm an internal leak.", ""]
        summary = pd.DataFrame({n: diagnosis_summary(df, n) for n in names}).T
        summary.index.name = "diagnoser"
        lines += [markdown_table(summary), ""]
        for name in names:
            table = confusion(df, name).set_index("true")
            table["correct"] = table["correct"].map({True: "yes", False: "no"})
            lines += [f"### Confusion, `{name}` (runs of every controller)", "",
                      markdown_table(table), ""]
    harm = harm_table(df, keys)
    if not harm.empty:
        shown = harm.set_index("case").assign(
            rmse_ratio=harm["rmse_ratio"].map(_fmt).to_numpy(),
            peak_ratio=harm["peak_ratio"].map(_fmt).to_numpy(),
            no_harm=harm["no_harm"].map({True: "yes", False: "no"}).to_numpy())
        lines += ["## Do no harm and help, against bc2", "",
                  f"Per case, the largest faulty-window RMSE ratio over the joints and the "
                  f"largest transient-peak ratio to `bc2` on the same case. Do no harm: RMSE "
                  f"<= {HARM_RMSE:g} x and peak <= {HARM_PEAK:g} x; help (plant faults, "
                  f"pressure-sensor bias and gain): RMSE <= {HELP_RMSE:g} x.", "",
                  markdown_table(harm_counts(harm)), "", markdown_table(shown), ""]
    return "\n".join(lines)


def _fmt(value: float) -> str:
    return "-" if not np.isfinite(value) else f"{value:.3g}"
