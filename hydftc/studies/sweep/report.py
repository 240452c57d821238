"""Summary plots and a Markdown report of a sweep's results table (matplotlib Agg, PNG).

Figures (each answers one question):
    * ``fault_size.png``: detection delay [s] and identification relative error [-] of the faulty
      actuator against the fault size, per controller (marker: fault profile).
    * ``tracking_rmse.png``: tracking RMSE [deg] per controller across the study, per window and
      joint (box plot with every run as a point).
    * ``detection_roc.png``: false-alarm rate against the detection threshold, per controller
      and position noise, and the ROC-style curve (detection rate on faulty actuators against
      false-alarm rate, one point per threshold).
    * ``failures.png``: share of the runs each controller fails per scenario (fault actuator,
      profile, size); a run fails if it did not finish or its faulty-window RMSE on any joint
      exceeds the limit.

Rates: the detection rate is the share of faulty actuator channels (fault size > 0) detected
after the onset; the false-alarm rate is the share of runs with at least one false alarm (a
detection before the onset or on an actuator without a fault, see `hydftc.studies.sweep.results`).
Controllers without a detector (a built-in whose switch is never or always on: BC2, BCA) are
left out of both.

A study over fault types (`hydftc.studies.sweep.catalogue.is_catalogue`) names its cases by
type, mode, target and size in the failure table, and adds the catalogue's and the diagnosis
sections (`hydftc.studies.sweep.verdicts`: confusion per diagnoser, do no harm and help against
BC2).
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from hydftc.controllers.backstepping import SWITCH_ALWAYS, SWITCH_NEVER
from hydftc.controllers.builtin import VARIANTS
from hydftc.core.atomic import save_figure_atomic
from hydftc.core.errors import RecordError
from hydftc.studies.sweep.catalogue import case_label, catalogue_markdown, is_catalogue
from hydftc.studies.sweep.results import (
    STATUS_OK,
    STUDY_FILE,
    TABLE_CSV,
    TABLE_PARQUET,
    load_table,
    write_bytes_atomic,
)
from hydftc.studies.sweep.verdicts import diagnosis_markdown

#: Columns of the results table the report cannot do without.
REQUIRED_COLUMNS = ("controller", "status")
#: Faulty-window RMSE above which a run counts as a failure of its controller [deg]: between
#: the paper's faulty-window RMSE of joint 2 for the proposed controller (0.3066 deg) and for
#: BC2 (0.7338 deg), Table 6.
RMSE_LIMIT = 0.5
#: Report file names.
FIGURES = {
    "fault_size": "fault_size.png",
    "tracking": "tracking_rmse.png",
    "roc": "detection_roc.png",
    "failures": "failures.png",
}
README = "README.md"
#: Resolution of the PNG figures [dots per inch].
DPI = 110
#: Scale of the fault-size axis: values shown in units of 1e-9 m^3/(s sqrt(Pa)).
SIZE_SCALE = 1e9
#: Failed runs listed in the Markdown summary (the table has all of them).
MAX_LISTED_FAILURES = 20


def _joints(df: pd.DataFrame) -> list[str]:
    return sorted({m[1] for c in df.columns if (m := re.fullmatch(r"faulty_(joint\d+)_rmse", c))},
                  key=lambda j: int(j[5:]))


def _controllers(df: pd.DataFrame) -> list[str]:
    return list(dict.fromkeys(df["controller"].dropna()))


def _ok(df: pd.DataFrame) -> pd.DataFrame:
    return df[df["status"] == STATUS_OK]


def has_detector(controller: str) -> bool:
    """Whether a controller's switch comes from a detector (not a built-in's constant s)."""
    variant = VARIANTS.get(controller)
    return variant is None or variant.switch not in (SWITCH_NEVER, SWITCH_ALWAYS)


def _empty(ax, text: str = "no data") -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="0.5")


# --------------------------------------------------------------------------- data
def fault_channel_frame(df: pd.DataFrame) -> pd.DataFrame:
    """One row per finished run with a fault of non-zero size.

    Columns: controller, profile, size, and the faulty actuator's detection delay [s] and
    identification relative error [-].
    """
    rows = []
    for _, row in _ok(df).iterrows():
        act = row.get("fault_actuator")
        if not isinstance(act, str) or act == "none" or not row.get("fault_size", 0) > 0:
            continue
        rows.append({
            "controller": row["controller"], "profile": row["fault_profile"],
            "size": float(row["fault_size"]),
            "delay": float(row.get(f"detection_delay_{act}", np.nan)),
            "identification": float(row.get(f"identification_relative_{act}", np.nan)),
        })
    return pd.DataFrame(rows, columns=["controller", "profile", "size", "delay",
                                       "identification"])


def detection_rates(df: pd.DataFrame) -> pd.DataFrame:
    """Detection and false-alarm rates per controller, position noise and threshold.

    Returns:
        Columns controller, position_std [rad], detection_threshold [N/s], runs,
        detection_rate, false_alarm_rate (rules in the module docstring).
    """
    actuators = [c.removeprefix("fault_final_") for c in df.columns if c.startswith("fault_final_")]
    rows = []
    ok = _ok(df)
    ok = ok[ok["controller"].map(has_detector)]
    for (ctrl, noise, threshold), group in ok.groupby(
        ["controller", "position_std", "detection_threshold"], dropna=False
    ):
        status = group[[f"detection_status_{a}" for a in actuators]]
        applicable = (status != "not_applicable").any(axis=1)
        group = group[applicable]
        if group.empty:
            continue
        faulty = detected = 0
        for a in actuators:
            has = group[f"fault_final_{a}"] > 0
            faulty += int(has.sum())
            detected += int((has & (group[f"detection_status_{a}"] == "detected")).sum())
        rows.append({
            "controller": ctrl, "position_std": noise, "detection_threshold": threshold,
            "runs": len(group), "detection_rate": detected / faulty if faulty else np.nan,
            "false_alarm_rate": float((group["false_alarms"] > 0).mean()),
        })
    return pd.DataFrame(rows, columns=["controller", "position_std", "detection_threshold",
                                       "runs", "detection_rate", "false_alarm_rate"])


def failure_table(df: pd.DataFrame, rmse_limit: float = RMSE_LIMIT) -> pd.DataFrame:
    """Failures per scenario (rows) and controller (columns) as "failed/runs" strings.

    A run fails if its status is not "ok" or its faulty-window RMSE on any joint exceeds
    `rmse_limit` [deg]. Rows: fault actuator, profile and size of the leakage fault, or in a
    study over fault types the case (type, mode, target, size: `case_label`); "invalid" for
    runs whose configuration did not resolve.
    """
    joints = _joints(df)
    rmse = df[[f"faulty_{j}_rmse" for j in joints]].max(axis=1) if joints else np.nan
    failed = (df["status"] != STATUS_OK) | (rmse > rmse_limit)
    size = df["fault_size"].map(lambda s: "invalid" if pd.isna(s) else f"{s * SIZE_SCALE:.3g}")
    scenario = (df["fault_actuator"].fillna("invalid").astype(str) + " / "
                + df["fault_profile"].fillna("invalid").astype(str) + " / " + size)
    typed = is_catalogue(df)
    if typed:
        valid = df["fault_size"].notna()
        scenario = df.apply(case_label, axis=1).where(valid, "invalid")
    frame = pd.DataFrame({"scenario": scenario, "controller": df["controller"],
                          "failed": failed.astype(int)})
    counts = frame.pivot_table(index="scenario", columns="controller", values="failed",
                               aggfunc=["sum", "count"], fill_value=0)
    table = pd.DataFrame(index=counts.index)
    for ctrl in _controllers(df):
        if ("sum", ctrl) in counts:
            table[ctrl] = [f"{s}/{n}" for s, n in zip(counts[("sum", ctrl)],
                                                      counts[("count", ctrl)], strict=True)]
    table.index.name = ("fault case (type mode, target size [its unit])" if typed else
                        "fault actuator / profile / size [1e-9 m^3/(s sqrt(Pa))]")
    return table


# --------------------------------------------------------------------------- figures
def plot_fault_size(df: pd.DataFrame, path: Path) -> Path:
    """Detection delay and identification error against fault size."""
    import matplotlib.pyplot as plt

    data = fault_channel_frame(df)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    markers = dict(zip(sorted(data["profile"].dropna().unique()), "osd^v<>", strict=False))
    for ax, column, label in zip(axes, ("delay", "identification"),
                                 ("detection delay [s]", "identification relative error [-]"),
                                 strict=True):
        shown = False
        for k, ctrl in enumerate(_controllers(df)):
            sub = data[(data["controller"] == ctrl) & data[column].notna()]
            if sub.empty:
                continue
            shown = True
            color = f"C{k}"
            for profile, part in sub.groupby("profile"):
                jitter = 1.0 + 0.03 * (k - 1)
                ax.scatter(part["size"] * SIZE_SCALE * jitter, part[column], s=14, alpha=0.5,
                           color=color, marker=markers.get(profile, "o"))
            med = sub.groupby("size")[column].median()
            ax.plot(med.index * SIZE_SCALE, med.values, color=color, label=f"{ctrl} (median)")
        for profile, marker in markers.items():
            ax.scatter([], [], color="0.4", marker=marker, label=profile)
        ax.set_xlabel("fault size C_t final [1e-9 m^3/(s sqrt(Pa))]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if shown:
            ax.legend(fontsize=8)
        else:
            _empty(ax)
    axes[0].set_title("Detection delay of the faulty actuator")
    axes[1].set_title("Leakage identification error (faulty window)")
    return _save(fig, path)


def plot_tracking(df: pd.DataFrame, path: Path) -> Path:
    """Tracking RMSE per controller, per window and joint."""
    import matplotlib.pyplot as plt

    ok, joints, ctrls = _ok(df), _joints(df), _controllers(df)
    fig, axes = plt.subplots(2, max(1, len(joints)), figsize=(5 * max(1, len(joints)), 7),
                             layout="constrained", squeeze=False)
    rng = np.random.default_rng(0)  # jitter of the points only
    for r, window in enumerate(("healthy", "faulty")):
        for c, joint in enumerate(joints):
            ax = axes[r, c]
            column = f"{window}_{joint}_rmse"
            data = [ok.loc[ok["controller"] == ctrl, column].dropna().to_numpy() for ctrl in ctrls]
            if not any(len(d) for d in data):
                _empty(ax)
                continue
            ax.boxplot([d if len(d) else [np.nan] for d in data], showfliers=False)
            ax.set_xticks(range(1, len(ctrls) + 1), ctrls)
            for k, d in enumerate(data):
                ax.scatter(k + 1 + rng.uniform(-0.15, 0.15, len(d)), d, s=8, alpha=0.4,
                           color=f"C{k}")
            ax.set_title(f"{window} window, {joint}")
            ax.set_ylabel("RMSE [deg]")
            ax.grid(alpha=0.3, axis="y")
    return _save(fig, path)


def plot_detection_roc(df: pd.DataFrame, path: Path) -> Path:
    """False-alarm rate against threshold and noise, and the ROC-style curve."""
    import matplotlib.pyplot as plt

    rates = detection_rates(df)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    if rates.empty:
        _empty(left)
        _empty(right)
        return _save(fig, path)
    numeric = pd.to_numeric(rates["detection_threshold"], errors="coerce")
    rates = rates.assign(threshold=numeric).sort_values("threshold")
    styles = ["-", "--", ":", "-."]
    noises = sorted(rates["position_std"].dropna().unique())
    for k, ctrl in enumerate(dict.fromkeys(rates["controller"])):
        for n, noise in enumerate(noises):
            sub = rates[(rates["controller"] == ctrl) & (rates["position_std"] == noise)]
            if sub.empty:
                continue
            style = dict(color=f"C{k}", linestyle=styles[n % len(styles)], marker="o")
            label = f"{ctrl}, noise {noise:.3g} rad"
            left.plot(sub["threshold"], sub["false_alarm_rate"], label=label, **style)
            right.plot(sub["false_alarm_rate"], sub["detection_rate"], label=label, **style)
            for _, row in sub.iterrows():
                right.annotate(f"{row['threshold']:.3g}", (row["false_alarm_rate"],
                               row["detection_rate"]), fontsize=7, xytext=(3, 3),
                               textcoords="offset points")
    if numeric.gt(0).all() and numeric.nunique() > 1:
        left.set_xscale("log")
    left.set_xlabel("detection threshold rho [N/s]")
    left.set_ylabel("false-alarm rate (share of runs)")
    left.set_title("False alarms against threshold and position noise")
    right.set_xlabel("false-alarm rate (share of runs)")
    right.set_ylabel("detection rate (share of faulty actuators)")
    right.set_title("Detection vs false alarms (labels: threshold [N/s])")
    for ax in (left, right):
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    right.set_xlim(-0.05, 1.05)
    return _save(fig, path)


def plot_failures(table: pd.DataFrame, path: Path, rmse_limit: float) -> Path:
    """Heat map of the failure share per scenario and controller."""
    import matplotlib.pyplot as plt

    def share(cell: str) -> float:
        failed, runs = (int(x) for x in cell.split("/"))
        return failed / runs if runs else np.nan

    values = table.map(share).to_numpy(dtype=float) if not table.empty else np.zeros((0, 0))
    fig, ax = plt.subplots(figsize=(2.0 + 1.3 * max(1, table.shape[1]),
                                    1.5 + 0.28 * max(1, table.shape[0])), layout="constrained")
    if values.size == 0:
        _empty(ax)
        return _save(fig, path)
    image = ax.imshow(values, cmap="Reds", vmin=0.0, vmax=1.0, aspect="auto")
    ax.set_xticks(range(table.shape[1]), table.columns)
    ax.set_yticks(range(table.shape[0]), table.index, fontsize=7)
    for i in range(table.shape[0]):
        for j in range(table.shape[1]):
            ax.text(j, i, table.iat[i, j], ha="center", va="center", fontsize=7)
    ax.set_title(f"Failed runs (not finished or faulty RMSE > {rmse_limit:g} deg)", fontsize=9)
    fig.colorbar(image, ax=ax, label="share failed")
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    save_figure_atomic(fig, path, DPI)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- report
def _markdown_table(frame: pd.DataFrame) -> str:
    header = [frame.index.name or "", *map(str, frame.columns)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for index, row in frame.iterrows():
        lines.append("| " + " | ".join([str(index), *map(str, row.tolist())]) + " |")
    return "\n".join(lines)


def controller_summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per controller: runs, failed runs, median faulty-window RMSE per joint [deg]."""
    rows = {}
    for ctrl in _controllers(df):
        sub = df[df["controller"] == ctrl]
        ok = _ok(sub)
        row: dict[str, int | str] = {
            "runs": len(sub), "not finished": int((sub["status"] != STATUS_OK).sum())}
        for joint in _joints(df):
            value = ok[f"faulty_{joint}_rmse"].median()
            row[f"median faulty RMSE {joint} [deg]"] = f"{value:.3f}"
        rows[ctrl] = row
    frame = pd.DataFrame.from_dict(rows, orient="index")
    frame.index.name = "controller"
    return frame


def write_report(
    sweep_dir: str | Path,
    out: str | Path | None = None,
    rmse_limit: float = RMSE_LIMIT,
    command: str | None = None,
) -> list[Path]:
    """Draw the summary figures and write ``README.md`` (and a copy of the CSV table).

    Args:
        sweep_dir: A sweep directory (``results.parquet`` / ``results.csv``).
        out: Report directory (default ``sweep_dir/report``).
        rmse_limit: Faulty-window RMSE above which a run counts as failed [deg].
        command: Command line shown in the report's header.

    Returns:
        The files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    sweep_dir = Path(sweep_dir)
    out = Path(out) if out is not None else sweep_dir / "report"
    df = read_table(sweep_dir)
    study = read_study(sweep_dir)
    failures = failure_table(df, rmse_limit)
    written = [
        plot_fault_size(df, out / FIGURES["fault_size"]),
        plot_tracking(df, out / FIGURES["tracking"]),
        plot_detection_roc(df, out / FIGURES["roc"]),
        plot_failures(failures, out / FIGURES["failures"], rmse_limit),
    ]
    written.append(write_bytes_atomic(out / TABLE_CSV, df.to_csv(index=False).encode()))
    text = report_markdown(df, study, failures, rmse_limit, command)
    if is_catalogue(df):
        text += "\n" + catalogue_markdown(df, _joints(df), _markdown_table)
    keys = [a["key"] for a in study.get("axes", []) if a["key"] != "controller"]
    extra = diagnosis_markdown(df, keys, _markdown_table)
    if extra:
        text += "\n" + extra
    written.append(write_bytes_atomic(out / README, text.encode()))
    return written


def read_table(sweep_dir: Path) -> pd.DataFrame:
    """The sweep's results table (see `load_table`), checked to be one.

    Raises:
        RecordError: The table is damaged (unreadable parquet or CSV) or lacks the columns a
            report needs; one line naming the file.
        FileNotFoundError: Neither table exists.
    """
    path = sweep_dir / (TABLE_PARQUET if (sweep_dir / TABLE_PARQUET).exists() else TABLE_CSV)
    try:
        df = load_table(sweep_dir)
    except FileNotFoundError:
        raise
    except (OSError, ValueError) as err:  # pyarrow's ArrowInvalid / IOError, pandas' ParserError
        reason = (str(err).strip().splitlines() or [type(err).__name__])[0]
        raise RecordError(f"{path}: damaged results table ({reason}); rerun the same `hydftc "
                          "sweep` command to rewrite it from runs/") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise RecordError(f"{path}: not a hydftc results table (no column {', '.join(missing)})")
    return df


def read_study(sweep_dir: Path) -> dict:
    """The sweep's ``study.json`` ({} if absent).

    Raises:
        RecordError: The file is not a JSON object (one line naming it).
    """
    path = sweep_dir / STUDY_FILE
    if not path.exists():
        return {}
    try:
        study = json.loads(path.read_bytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise RecordError(f"{path}: damaged study file ({err})") from None
    if not isinstance(study, dict):
        raise RecordError(f"{path}: damaged study file (a JSON {type(study).__name__}, "
                          "not an object)")
    return study


def report_markdown(
    df: pd.DataFrame,
    study: dict,
    failures: pd.DataFrame,
    rmse_limit: float,
    command: str | None = None,
) -> str:
    """The Markdown summary with the figures embedded."""
    name = study.get("name", "sweep")
    ok = int((df["status"] == STATUS_OK).sum())
    wall = float(df["wall_time"].sum())
    source = Path(study.get("study_file", "")).name
    lines = [
        f"# Sweep `{name}`",
        "",
        "*Generated by `hydftc report`; do not edit by hand.*"
        + (f" Regenerate with `{command}`." if command else ""),
        "",
        study.get("description", ""),
        "",
        f"Study file: `{source}`; {len(df)} runs, {ok} finished, {len(df) - ok} failed; "
        f"{wall:.0f} s of run wall time in total. Table: [`{TABLE_CSV}`]({TABLE_CSV}) "
        "(columns in `hydftc/studies/sweep/results.py`).",
        "",
    ]
    axes = study.get("axes", [])
    if axes:
        lines += ["| swept key | values |", "|---|---|"]
        for axis in axes:
            values = ", ".join(_fmt(v) for v in axis["values"])
            group = f" (group {axis['group']})" if axis.get("group") else ""
            lines.append(f"| `{axis['key']}`{group} | {values} |")
        lines.append("")
    lines += ["## Controllers", "", _markdown_table(controller_summary(df)), "",
              "## Detection delay and identification error against fault size", "",
              f"![fault size]({FIGURES['fault_size']})", "",
              "## Tracking RMSE across the study", "", f"![tracking]({FIGURES['tracking']})", "",
              "## False alarms, threshold and noise", "",
              "Detection rate: share of faulty actuators (size > 0) detected after the onset; "
              "false-alarm rate: share of runs with a detection before the onset or on a "
              "healthy actuator (size 0 counts as healthy). Controllers without a detector "
              "(BC2: never switches; BCA: always on) are not shown.", "",
              f"![roc]({FIGURES['roc']})", ""]
    rates = detection_rates(df)
    if not rates.empty:
        shown = rates.set_index("controller").map(_fmt)
        lines += [_markdown_table(shown), ""]
    lines += ["## Which scenarios each controller fails", "",
              f"A run fails if it did not finish or its faulty-window RMSE on any joint exceeds "
              f"{rmse_limit:g} deg (cells: failed/runs).", "",
              f"![failures]({FIGURES['failures']})", "", _markdown_table(failures), ""]
    bad = df[df["status"] != STATUS_OK]
    if not bad.empty:
        lines += [f"### Runs that did not finish ({len(bad)})", "",
                  "| run | controller | error |", "|---|---|---|"]
        for _, row in bad.head(MAX_LISTED_FAILURES).iterrows():
            error = str(row["error"]).replace("|", "\\|").replace("\n", " ")
            lines.append(f"| `{row['run_id']}` | {row['controller']} | {error} |")
        if len(bad) > MAX_LISTED_FAILURES:
            lines.append(f"| ... | | {len(bad) - MAX_LISTED_FAILURES} more in {TABLE_CSV} |")
        lines.append("")
    return "\n".join(lines)


def _fmt(value: object) -> str:
    if isinstance(value, float):
        return "nan" if np.isnan(value) else f"{value:.4g}"
    return str(value)


__all__: Sequence[str] = [
    "RMSE_LIMIT", "controller_summary", "detection_rates", "failure_table",
    "fault_channel_frame", "write_report",
]
