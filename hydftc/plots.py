"""The paper's Figures 6-14 drawn from run records, controllers overlaid.

Figures (file stem: content, one subplot per joint or actuator, unit):

* ``fig06_tracking``: q per controller and q_d (black dotted) [deg]
* ``fig07_errors``: tracking error q - q_d at every controller sample [deg]
* ``fig08_detection``: detection switch s [-]
* ``fig09_leakage``: identified C_t_hat per controller, true C_t (black) [m^3/(s sqrt(Pa))]
* ``fig10_mismatched``: x4_hat (solid) and true x4 (dashed) per controller [rad/s^2]
* ``fig11_matched``: x5_hat (solid) and true x5 (dashed) per controller [N/s]
* ``fig12_pressures_<actuator>``: P1 and P2 of actuator 1; ``fig13_pressures_<actuator>``
  for actuator 2 (and any further actuator) [bar]
* ``fig14_control``: valve voltage u [V]

Fault onsets (``[[faults]]`` of each record's config) are vertical grey dashed lines. Series
that are all NaN are skipped; Figures 10 and 11 draw only records that have the estimate.
Matplotlib is used through its object API with the Agg canvas: no pyplot state, no display.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hydftc.atomic import save_figure_atomic
from hydftc.errors import RecordError
from hydftc.record import LoadedRun

#: rad -> deg.
DEG = 180.0 / np.pi
#: Pa -> bar.
BAR = 1.0e-5
#: Height of one subplot [inch]; width of a figure [inch].
PANEL_HEIGHT, FIGURE_WIDTH = 2.2, 8.0
#: Raster resolution of PNG files [dot/inch].
DPI = 150
#: Style of the fault onset markers and of signals common to every record.
ONSET_STYLE = {"color": "0.45", "linestyle": "--", "linewidth": 0.9}
SHARED_COLOR = "black"


class Line(NamedTuple):
    """One signal drawn in a subplot.

    Attributes:
        field: `Trace` field name.
        label: Legend label of the signal (prefixed by the controller unless shared).
        style: Matplotlib linestyle.
        shared: The same in every record (e.g. q_d): drawn once, in black.
    """

    field: str
    label: str
    style: str = "-"
    shared: bool = False


class Panel(NamedTuple):
    """One subplot: some lines of column `column` (joint or actuator index)."""

    column: int
    title: str
    lines: tuple[Line, ...]


class FigureSpec(NamedTuple):
    """What one figure shows.

    Attributes:
        stem: File name without extension, e.g. "fig06_tracking".
        title: Figure title (the paper's caption).
        ylabel: Quantity and unit of every subplot's y axis.
        scale: Factor from the recorded SI unit to the plotted unit.
        panels: The subplots, top to bottom.
        requires: A record is drawn only if this field has a finite value (None: always).
    """

    stem: str
    title: str
    ylabel: str
    scale: float
    panels: tuple[Panel, ...]
    requires: str | None = None


class Plot(NamedTuple):
    """A drawn figure and its file stem."""

    stem: str
    figure: Figure


# --------------------------------------------------------------------------- helpers
def _check(records: Sequence[LoadedRun]) -> None:
    if not records:
        raise RecordError("no run record given to plot")
    first = records[0]
    for record in records[1:]:
        if record.joint_names != first.joint_names:
            raise RecordError(
                f"{record.path}: joints {list(record.joint_names)} differ from "
                f"{list(first.joint_names)} of {first.path}; only records of one robot overlay"
            )


def _labels(records: Sequence[LoadedRun]) -> list[str]:
    """Legend names: the controller, numbered where two records share it."""
    names = [r.controller for r in records]
    return [f"{n} [{i + 1}]" if names.count(n) > 1 else n for i, n in enumerate(names)]


def _onsets(records: Sequence[LoadedRun]) -> list[float]:
    return sorted({float(f["onset"]) for r in records for f in r.config.get("faults", ())})


def _series(record: LoadedRun, field: str, column: int) -> tuple[np.ndarray, np.ndarray]:
    trace = record.trace
    time = trace.error_time if field == "error" else trace.time
    return time, getattr(trace, field)[:, column]


def _joint_panels(records: Sequence[LoadedRun], lines: tuple[Line, ...]) -> tuple[Panel, ...]:
    _check(records)
    record = records[0]
    return tuple(Panel(j, f"joint {j + 1} ({name})", lines)
                 for j, name in enumerate(record.joint_names))


def _actuator_panels(records: Sequence[LoadedRun], lines: tuple[Line, ...]) -> tuple[Panel, ...]:
    _check(records)
    record = records[0]
    return tuple(Panel(i, f"actuator {i + 1} ({name})", lines)
                 for i, name in enumerate(record.actuator_names))


def _draw_panel(ax, records, labels, spec: FigureSpec, panel: Panel) -> None:
    drawn_shared: list[np.ndarray] = []
    several = sum(not line.shared for line in panel.lines) > 1
    for k, (record, name) in enumerate(zip(records, labels, strict=True)):
        for line in panel.lines:
            time, values = _series(record, line.field, panel.column)
            if not np.isfinite(values).any():
                continue
            if line.shared:
                if any(np.array_equal(values, d, equal_nan=True) for d in drawn_shared):
                    continue
                drawn_shared.append(values)
                color, label = SHARED_COLOR, line.label
            else:
                color, label = f"C{k}", f"{name}: {line.label}" if several else name
            # Earlier records on top: the first record (e.g. proposed) stays visible.
            ax.plot(time, values * spec.scale, linestyle=line.style, color=color,
                    linewidth=1.0, label=label, zorder=2 + len(records) - k)
    ax.set_title(panel.title, fontsize="medium")
    ax.set_ylabel(spec.ylabel)
    ax.grid(True, linewidth=0.3)


def _draw(records: Sequence[LoadedRun], spec: FigureSpec) -> Plot:
    """The figure of `spec`: one subplot per panel, records overlaid, onsets marked."""
    _check(records)
    labels = _labels(records)
    if spec.requires is not None:
        keep = [k for k, r in enumerate(records)
                if np.isfinite(getattr(r.trace, spec.requires)).any()]
        records, labels = [records[k] for k in keep], [labels[k] for k in keep]
    figure = Figure(figsize=(FIGURE_WIDTH, PANEL_HEIGHT * len(spec.panels) + 0.9),
                    layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(len(spec.panels), 1, sharex=True, squeeze=False)[:, 0]
    onsets = _onsets(records)
    for ax, panel in zip(axes, spec.panels, strict=True):
        _draw_panel(ax, records, labels, spec, panel)
        for k, onset in enumerate(onsets):
            ax.axvline(onset, label="fault onset" if k == 0 else None, **ONSET_STYLE)
    if not records:
        axes[0].text(0.5, 0.5, "no record has this estimate", transform=axes[0].transAxes,
                     ha="center", va="center")
    axes[-1].set_xlabel("time [s]")
    end = max((float(np.nanmax(r.trace.time)) for r in records), default=None)
    if end:
        axes[-1].set_xlim(0.0, end)
    handles = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, handle)
    if handles:
        figure.legend(list(handles.values()), list(handles), loc="outside lower center",
                      ncol=min(len(handles), 5), fontsize="small")
    figure.suptitle(spec.title)
    return Plot(spec.stem, figure)


# --------------------------------------------------------------------------- figures
def plot_tracking(records: Sequence[LoadedRun]) -> Plot:
    """Fig. 6: position tracking q and q_d per joint [deg]."""
    lines = (Line("position", "q"), Line("desired", "q_d (reference)", ":", shared=True))
    return _draw(records, FigureSpec("fig06_tracking", "Fig. 6. Position tracking",
                                     "q [deg]", DEG, _joint_panels(records, lines)))


def plot_errors(records: Sequence[LoadedRun]) -> Plot:
    """Fig. 7: tracking errors q - q_d per joint, at every controller sample [deg]."""
    return _draw(records, FigureSpec("fig07_errors", "Fig. 7. Position tracking errors",
                                     "e [deg]", DEG,
                                     _joint_panels(records, (Line("error", "e"),))))


def plot_detection(records: Sequence[LoadedRun]) -> Plot:
    """Fig. 8: fault detection switch s per actuator [-]."""
    return _draw(records, FigureSpec("fig08_detection", "Fig. 8. Fault detection", "s [-]",
                                     1.0, _actuator_panels(records, (Line("switch", "s"),))))


def plot_leakage(records: Sequence[LoadedRun]) -> Plot:
    """Fig. 9: identified vs true internal leakage per actuator [m^3/(s sqrt(Pa))]."""
    lines = (Line("leakage_estimate", "C_t_hat"), Line("leakage_true", "C_t (true)", ":", True))
    return _draw(records, FigureSpec("fig09_leakage", "Fig. 9. Internal leakage identification",
                                     r"$C_t$ [m$^3$/(s$\sqrt{\mathrm{Pa}}$)]", 1.0,
                                     _actuator_panels(records, lines)))


def plot_mismatched(records: Sequence[LoadedRun]) -> Plot:
    """Fig. 10: mismatched lumped disturbance x4_hat vs true x4 per joint [rad/s^2]."""
    lines = (Line("mismatched_estimate", "x4_hat"), Line("mismatched_true", "x4 (true)", "--"))
    return _draw(records, FigureSpec(
        "fig10_mismatched", "Fig. 10. Mismatched lumped disturbance estimation",
        r"$x_4$ [rad/s$^2$]", 1.0, _joint_panels(records, lines), "mismatched_estimate"))


def plot_matched(records: Sequence[LoadedRun]) -> Plot:
    """Fig. 11: matched lumped disturbance x5_hat vs true x5 per actuator [N/s]."""
    lines = (Line("matched_estimate", "x5_hat"), Line("matched_true", "x5 (true)", "--"))
    return _draw(records, FigureSpec(
        "fig11_matched", "Fig. 11. Matched lumped disturbance estimation", r"$x_5$ [N/s]", 1.0,
        _actuator_panels(records, lines), "matched_estimate"))


def pressure_stem(index: int, actuator: str) -> str:
    """File stem of actuator `index`'s pressures: Fig. 12 for the first, 13 for the others."""
    return f"fig{12 + min(index, 1)}_pressures_{actuator}"


def plot_pressures(records: Sequence[LoadedRun]) -> list[Plot]:
    """Figs. 12-13: P1 and P2 of every actuator, one figure per actuator [bar]."""
    _check(records)
    plots = []
    for i, name in enumerate(records[0].actuator_names):
        panels = (Panel(i, "chamber 1 (P1)", (Line("pressure_cap", "P1"),)),
                  Panel(i, "chamber 2 (P2)", (Line("pressure_rod", "P2"),)))
        plots.append(_draw(records, FigureSpec(
            pressure_stem(i, name), f"Fig. {12 + min(i, 1)}. Chamber pressures of actuator "
            f"{i + 1} ({name})", "P [bar]", BAR, panels)))
    return plots


def plot_control(records: Sequence[LoadedRun]) -> Plot:
    """Fig. 14: control signals (valve voltages) per actuator [V]."""
    return _draw(records, FigureSpec("fig14_control", "Fig. 14. Control signals", "u [V]", 1.0,
                                     _actuator_panels(records, (Line("command", "u"),))))


def all_plots(records: Sequence[LoadedRun]) -> list[Plot]:
    """Figures 6-14 of `records`, in order."""
    _check(records)
    single = (plot_tracking, plot_errors, plot_detection, plot_leakage, plot_mismatched,
              plot_matched)
    return [*(draw(records) for draw in single), *plot_pressures(records), plot_control(records)]


def plot_records(
    records: Sequence[LoadedRun], out_dir: str | Path, formats: Sequence[str] = ("png", "pdf")
) -> list[Path]:
    """Draw Figures 6-14 of `records` (overlaid) and save them in `out_dir`.

    Args:
        records: Loaded run records of one robot (see `hydftc.load_run`).
        out_dir: Directory for the files (created if needed).
        formats: File formats, e.g. ("png",) or ("png", "pdf").

    Returns:
        The files written, figure by figure, format by format.

    Raises:
        RecordError: If no record is given or the records are of different robots.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for plot in all_plots(records):
        for fmt in formats:
            path = out / f"{plot.stem}.{fmt}"
            written.append(save_figure_atomic(plot.figure, path, DPI))
    return written
