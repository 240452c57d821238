"""The paper's Figures 6-14 drawn from runs (simulated or loaded), controllers overlaid.

Figures (file stem: content, one subplot per joint or actuator, unit):

* ``fig06_tracking``: q per controller and q_d (black dotted) [deg]
* ``fig07_errors``: tracking error q - q_d at every controller sample [deg]
* ``fig08_detection``: detection switch s (0 off, 1 fault detected)
* ``fig09_leakage``: identified C_t_hat and true C_t (black dashed), and below it the
  identification error C_t_hat - C_t [1e-9 m^3/(s sqrt(Pa))]
* ``fig10_mismatched``: x4_hat and true x4 (dashed), estimation error below [rad/s^2]
* ``fig11_matched``: x5_hat and true x5 (dashed), estimation error below [kN/s]
* ``fig12_pressures_<actuator>``: P1 and P2 of actuator 1; ``fig13_pressures_<actuator>``
  for actuator 2 (and any further actuator) [bar]
* ``fig14_control``: valve voltage u [V]
* ``contact_forces`` (runs with ``[[contact]]`` only): x, y and z of each contact's world-frame
  force, true plant [N]

Controllers: each has a fixed colour and place whatever the order the runs are given in: the
paper's three first (proposed, bc2, bca), then the others by name (`controller_order`,
`controller_color`); the legend reads in that order and the first is drawn on top. Figures 8-13
show one controller's internals (the paper shows the proposed one): by default the proposed
controller if it is among the runs, else the first in that order; ``controllers=`` chooses.

Fault onsets (``[[faults]]`` of each run's config) are vertical grey lines, one line style and
legend entry per fault type. Series that are all NaN are skipped; Figures 10 and 11 draw only runs
that have the estimate. Matplotlib is used through its object API with the Agg canvas: no pyplot
state, no display.

A run is anything with ``controller``, ``config``, ``trace``, ``joint_names`` and
``actuator_names`` (a `hydftc.results.run_result.RunResult`); this module does not import that type.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hydftc.controllers.names import BC2, BCA, PROPOSED
from hydftc.controllers.names import PAPER_CONTROLLERS as CONTROLLERS
from hydftc.core.atomic import save_figure_atomic
from hydftc.core.errors import RecordError
from hydftc.faults import parse_faults
from hydftc.simulation.trace import Trace

#: rad -> deg.
DEG = 180.0 / np.pi
#: Pa -> bar.
BAR = 1.0e-5
#: N/s -> kN/s.
KILO_PER = 1.0e-3
#: m^3/(s sqrt(Pa)) -> 1e-9 m^3/(s sqrt(Pa)) (the paper's faults are 0.7e-9 and 1.5e-9).
NANO_PER = 1.0e9
#: Height of one subplot [inch]; width of a figure [inch].
PANEL_HEIGHT, FIGURE_WIDTH = 2.2, 8.0
#: Raster resolution of PNG files [dot/inch].
DPI = 150
#: Style of the fault onset markers and of signals common to every run.
ONSET_STYLE = {"color": "0.45", "linestyle": "--", "linewidth": 0.9}
SHARED_COLOR = "black"
#: Colours of the paper's controllers (matplotlib's tab10 C0-C2), fixed wherever runs come from.
PAPER_COLORS = {PROPOSED: "C0", BC2: "C1", BCA: "C2"}
#: Colours of any other controller, picked by a stable hash of its name (C3-C9).
OTHER_COLORS = tuple(f"C{k}" for k in range(3, 10))
#: Whose internals Figures 8-13 show by default (the paper shows the proposed controller's).
DETAIL_CONTROLLER = PROPOSED


class RunLike(Protocol):
    """What a figure reads of a run (a `hydftc.results.run_result.RunResult` has all of it)."""

    @property
    def controller(self) -> str: ...  # noqa: D102

    @property
    def config(self) -> dict: ...  # noqa: D102

    @property
    def trace(self) -> Trace: ...  # noqa: D102

    @property
    def joint_names(self) -> tuple[str, ...]: ...  # noqa: D102

    @property
    def actuator_names(self) -> tuple[str, ...]: ...  # noqa: D102


class Line(NamedTuple):
    """One signal drawn in a subplot.

    Attributes:
        field: `Trace` field name.
        label: Legend label of the signal (prefixed by the controller unless shared).
        style: Matplotlib linestyle.
        shared: A reference or true value: drawn once in black where runs agree.
        minus: `Trace` field subtracted from `field` (an estimation error), or None.
    """

    field: str
    label: str
    style: str = "-"
    shared: bool = False
    minus: str | None = None


class Panel(NamedTuple):
    """One subplot: some lines of column `column` (joint or actuator index)."""

    column: int
    title: str
    lines: tuple[Line, ...]
    ylabel: str | None = None


class FigureSpec(NamedTuple):
    """What one figure shows.

    Attributes:
        stem: File name without extension, e.g. "fig06_tracking".
        title: Figure title (the paper's caption).
        ylabel: Quantity and unit of the subplots' y axes (a panel may have its own).
        scale: Factor from the recorded SI unit to the plotted unit.
        panels: The subplots, top to bottom.
        requires: A run is drawn only if this field has a finite value (None: always).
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


# --------------------------------------------------------------------------- controllers
def controller_order(names: Sequence[str]) -> list[str]:
    """`names` without repeats, the paper's three first in its order, then the others by name."""
    unique = list(dict.fromkeys(names))
    return ([n for n in CONTROLLERS if n in unique]
            + sorted(n for n in unique if n not in CONTROLLERS))


def controller_color(name: str) -> str:
    """The fixed colour of controller `name` (the same in every figure and every call)."""
    if name in PAPER_COLORS:
        return PAPER_COLORS[name]
    return OTHER_COLORS[zlib.crc32(name.encode()) % len(OTHER_COLORS)]


def sort_runs(records: Sequence[RunLike]) -> list[RunLike]:
    """`records` in `controller_order` of their controllers (stable for equal names)."""
    rank = {name: k for k, name in enumerate(controller_order([r.controller for r in records]))}
    return sorted(records, key=lambda r: rank[r.controller])


def select_runs(records: Sequence[RunLike], controllers: Sequence[str] | None) -> list[RunLike]:
    """The runs of `controllers` (all if None), in `controller_order`.

    Raises:
        RecordError: If a named controller has no run among `records`.
    """
    if controllers is None:
        return sort_runs(records)
    have = {r.controller for r in records}
    missing = [c for c in controllers if c not in have]
    if missing:
        raise RecordError(f"no run of controller {', '.join(map(repr, missing))} among the "
                          f"runs given (controllers: {', '.join(controller_order(sorted(have)))})")
    return sort_runs([r for r in records if r.controller in controllers])


def detail_runs(records: Sequence[RunLike]) -> list[RunLike]:
    """Runs whose internals Figures 8-13 show by default.

    The proposed controller's if it is among `records`, else the first controller's in
    `controller_order`.
    """
    ordered = sort_runs(records)
    names = [r.controller for r in ordered]
    name = DETAIL_CONTROLLER if DETAIL_CONTROLLER in names else names[0] if names else None
    return [r for r in ordered if r.controller == name]


# --------------------------------------------------------------------------- helpers
def _where(record: RunLike) -> str:
    return str(getattr(record, "path", None) or record.controller)


def _check(records: Sequence[RunLike]) -> None:
    if not records:
        raise RecordError("no run record given to plot")
    first = records[0]
    for record in records[1:]:
        if record.joint_names != first.joint_names:
            raise RecordError(
                f"{_where(record)}: joints {list(record.joint_names)} differ from "
                f"{list(first.joint_names)} of {_where(first)}; only runs of one robot overlay"
            )


def _labels(records: Sequence[RunLike]) -> list[str]:
    """Legend names: the controller, numbered where two runs share it."""
    names = [r.controller for r in records]
    return [f"{n} [{i + 1}]" if names.count(n) > 1 else n for i, n in enumerate(names)]


#: Line styles of the fault onsets, one per fault type in order of first appearance.
ONSET_LINESTYLES = ("--", ":", "-.", (0, (5, 1, 1, 1)), (0, (1, 3)))


def _onsets(records: Sequence[RunLike]) -> list[tuple[float, str]]:
    """(onset [s], fault type) of every fault of the runs, by time."""
    return sorted({(fault.onset, fault.type) for r in records
                   for fault in parse_faults(r.config.get("faults", ()))})


def _series(record: RunLike, line: Line, column: int) -> tuple[np.ndarray, np.ndarray]:
    trace = record.trace
    time = trace.error_time if line.field == "error" else trace.time
    values = getattr(trace, line.field)[:, column]
    if line.minus is not None:
        values = values - getattr(trace, line.minus)[:, column]
    return time, values


def _joint_panels(records: Sequence[RunLike], lines: tuple[Line, ...],
                  error: Line | None = None, error_label: str | None = None) -> tuple[Panel, ...]:
    _check(records)
    return _panels("joint", records[0].joint_names, lines, error, error_label)


def _actuator_panels(records: Sequence[RunLike], lines: tuple[Line, ...],
                     error: Line | None = None, error_label: str | None = None
                     ) -> tuple[Panel, ...]:
    _check(records)
    return _panels("actuator", records[0].actuator_names, lines, error, error_label)


def _panels(what: str, names: Sequence[str], lines: tuple[Line, ...], error: Line | None,
            error_label: str | None) -> tuple[Panel, ...]:
    """One panel per column; with `error`, an estimation-error panel under each."""
    panels = []
    for k, name in enumerate(names):
        panels.append(Panel(k, f"{what} {k + 1} ({name})", lines))
        if error is not None:
            panels.append(Panel(k, f"{what} {k + 1} ({name}): estimation error", (error,),
                                error_label))
    return tuple(panels)


def _draw_panel(ax, records, labels, spec: FigureSpec, panel: Panel) -> None:
    drawn_shared: list[np.ndarray] = []
    several = sum(not line.shared for line in panel.lines) > 1
    for k, (record, name) in enumerate(zip(records, labels, strict=True)):
        color = controller_color(record.controller)
        for line in panel.lines:
            time, values = _series(record, line, panel.column)
            if not np.isfinite(values).any():
                continue
            if line.shared and not drawn_shared:
                drawn_shared.append(values)
                shown, label = SHARED_COLOR, line.label
            elif line.shared and any(np.array_equal(values, d, equal_nan=True)
                                     for d in drawn_shared):
                continue
            else:  # a run's own signal, or a true value that differs between runs
                shown = color
                label = f"{name}: {line.label}" if several or line.shared else name
            # The first run in controller order (e.g. proposed) is drawn on top.
            ax.plot(time, values * spec.scale, linestyle=line.style, color=shown,
                    linewidth=1.0, label=label, zorder=2 + len(records) - k)
    ax.set_title(panel.title, fontsize="medium")
    ax.set_ylabel(panel.ylabel or spec.ylabel)
    ax.grid(True, linewidth=0.3)


def _figure(rows: int) -> tuple[Figure, np.ndarray]:
    figure = Figure(figsize=(FIGURE_WIDTH, PANEL_HEIGHT * rows + 0.9), layout="constrained")
    FigureCanvasAgg(figure)
    return figure, figure.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]


def _legend(figure: Figure, axes: Any) -> None:
    """One legend under the figure: runs in controller order, then references and onsets."""
    handles: dict[str, Any] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, handle)
    if handles:
        figure.legend(list(handles.values()), list(handles), loc="outside lower center",
                      ncol=min(len(handles), 5), fontsize="small")


def _draw(records: Sequence[RunLike], spec: FigureSpec) -> Plot:
    """The figure of `spec`: one subplot per panel, runs overlaid, onsets marked."""
    _check(records)
    records = sort_runs(records)
    labels = _labels(records)
    if spec.requires is not None:
        keep = [k for k, r in enumerate(records)
                if np.isfinite(getattr(r.trace, spec.requires)).any()]
        records, labels = [records[k] for k in keep], [labels[k] for k in keep]
    figure, axes = _figure(len(spec.panels))
    onsets = _onsets(records)
    for ax, panel in zip(axes, spec.panels, strict=True):
        _draw_panel(ax, records, labels, spec, panel)
        types = list(dict.fromkeys(kind for _, kind in onsets))
        for onset, kind in onsets:
            style = {**ONSET_STYLE,
                     "linestyle": ONSET_LINESTYLES[types.index(kind) % len(ONSET_LINESTYLES)]}
            ax.axvline(onset, label=f"onset: {kind}", **style)
    if not records:
        axes[0].text(0.5, 0.5, "no run has this estimate", transform=axes[0].transAxes,
                     ha="center", va="center")
    axes[-1].set_xlabel("time [s]")
    end = max((float(np.nanmax(r.trace.time)) for r in records), default=None)
    if end:
        axes[-1].set_xlim(0.0, end)
    _legend(figure, axes)
    figure.suptitle(spec.title)
    return Plot(spec.stem, figure)


# --------------------------------------------------------------------------- figures
def plot_tracking(records: Sequence[RunLike]) -> Plot:
    """Fig. 6: position tracking q and q_d per joint [deg]."""
    lines = (Line("position", "q"), Line("desired", "q_d (reference)", ":", shared=True))
    return _draw(records, FigureSpec("fig06_tracking", "Fig. 6. Position tracking",
                                     "q [deg]", DEG, _joint_panels(records, lines)))


def plot_errors(records: Sequence[RunLike]) -> Plot:
    """Fig. 7: tracking errors q - q_d per joint, at every controller sample [deg]."""
    return _draw(records, FigureSpec("fig07_errors", "Fig. 7. Position tracking errors",
                                     "e [deg]", DEG,
                                     _joint_panels(records, (Line("error", "e"),))))


def plot_detection(records: Sequence[RunLike]) -> Plot:
    """Fig. 8: fault detection switch s per actuator (0 off, 1 fault detected)."""
    plot = _draw(records, FigureSpec("fig08_detection", "Fig. 8. Fault detection",
                                     "switch s [0 off, 1 on]", 1.0,
                                     _actuator_panels(records, (Line("switch", "s"),))))
    for ax in plot.figure.axes:
        ax.set_yticks([0.0, 1.0], ["off", "detected"])
        ax.set_ylim(-0.15, 1.15)
    return plot


def plot_leakage(records: Sequence[RunLike]) -> Plot:
    """Fig. 9: identified vs true internal leakage per actuator, and its error."""
    unit = r"[$10^{-9}$ m$^3$/(s$\sqrt{\mathrm{Pa}}$)]"
    lines = (Line("leakage_estimate", "C_t_hat"),
             Line("leakage_true", "C_t (true)", "--", shared=True))
    error = Line("leakage_estimate", "C_t_hat - C_t", minus="leakage_true")
    return _draw(records, FigureSpec(
        "fig09_leakage", "Fig. 9. Internal leakage identification", rf"$C_t$ {unit}",
        NANO_PER, _actuator_panels(records, lines, error, rf"$\hat C_t - C_t$ {unit}")))


def plot_mismatched(records: Sequence[RunLike]) -> Plot:
    """Fig. 10: mismatched lumped disturbance x4_hat vs true x4 per joint, and its error."""
    lines = (Line("mismatched_estimate", "x4_hat"),
             Line("mismatched_true", "x4 (true)", "--", shared=True))
    error = Line("mismatched_estimate", "x4_hat - x4", minus="mismatched_true")
    return _draw(records, FigureSpec(
        "fig10_mismatched", "Fig. 10. Mismatched lumped disturbance estimation",
        r"$x_4$ [rad/s$^2$]", 1.0,
        _joint_panels(records, lines, error, r"$\hat x_4 - x_4$ [rad/s$^2$]"),
        "mismatched_estimate"))


def plot_matched(records: Sequence[RunLike]) -> Plot:
    """Fig. 11: matched lumped disturbance x5_hat vs true x5 per actuator, and its error."""
    lines = (Line("matched_estimate", "x5_hat"),
             Line("matched_true", "x5 (true)", "--", shared=True))
    error = Line("matched_estimate", "x5_hat - x5", minus="matched_true")
    return _draw(records, FigureSpec(
        "fig11_matched", "Fig. 11. Matched lumped disturbance estimation", r"$x_5$ [kN/s]",
        KILO_PER, _actuator_panels(records, lines, error, r"$\hat x_5 - x_5$ [kN/s]"),
        "matched_estimate"))


def pressure_stem(index: int, actuator: str) -> str:
    """File stem of actuator `index`'s pressures: Fig. 12 for the first, 13 for the others."""
    return f"fig{12 + min(index, 1)}_pressures_{actuator}"


def plot_pressures(records: Sequence[RunLike]) -> list[Plot]:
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


def plot_control(records: Sequence[RunLike]) -> Plot:
    """Fig. 14: control signals (valve voltages) per actuator [V]."""
    return _draw(records, FigureSpec("fig14_control", "Fig. 14. Control signals", "u [V]", 1.0,
                                     _actuator_panels(records, (Line("command", "u"),))))


def plot_contact(records: Sequence[RunLike]) -> Plot:
    """Contact forces: x, y and z of each `[[contact]]`'s world-frame force [N]."""
    _check(records)
    panels = tuple(
        Panel(3 * k + axis, f"contact {k + 1} ({entry['kind']} at {entry['frame']}): F_{name}",
              (Line("contact_force", f"F_{name}"),))
        for k, entry in enumerate(records[0].config.get("contact", []))
        for axis, name in enumerate("xyz"))
    return _draw(records, FigureSpec("contact_forces", "Contact forces (world frame, true plant)",
                                     "F [N]", 1.0, panels))


def _has_contact(records: Sequence[RunLike]) -> bool:
    return bool(records[0].config.get("contact"))


_OVERVIEW = {"tracking": plot_tracking, "errors": plot_errors, "control": plot_control,
             "contact": plot_contact}
_DETAIL = {"detection": plot_detection, "leakage": plot_leakage,
           "mismatched": plot_mismatched, "matched": plot_matched}


def figure_kinds(records: Sequence[RunLike]) -> list[str]:
    """Names of the figures of `records`, in order (``pressures_<actuator>`` per actuator)."""
    _check(records)
    return ["tracking", "errors", *_DETAIL,
            *(f"pressures_{name}" for name in records[0].actuator_names), "control",
            *(["contact"] if _has_contact(records) else [])]


def figure(records: Sequence[RunLike], kind: str, controllers: Sequence[str] | None = None
           ) -> Plot:
    """The figure `kind` (see `figure_kinds`) of `records`.

    Args:
        records: Runs of one robot.
        kind: Figure name, e.g. "errors" or "pressures_hip_cylinder".
        controllers: Whose runs to show; None: every run in Figures 6, 7 and 14, and the
            `detail_runs` in Figures 8-13.

    Raises:
        RecordError: An unknown kind (the message lists the valid ones), no run, or runs of
            different robots.
    """
    kinds = figure_kinds(records)
    if kind not in kinds:
        raise RecordError(f"figure kind {kind!r} is not one of {', '.join(kinds)}")
    chosen = select_runs(records, controllers)
    shown = chosen if controllers is not None or kind in _OVERVIEW else detail_runs(chosen)
    if kind.startswith("pressures_"):
        index = kinds.index(kind) - kinds.index("matched") - 1
        return plot_pressures(shown)[index]
    return {**_OVERVIEW, **_DETAIL}[kind](shown)


def all_plots(records: Sequence[RunLike], controllers: Sequence[str] | None = None
              ) -> list[Plot]:
    """Figures 6-14 of `records`, in order (see `figure` for `controllers`)."""
    chosen = select_runs(records, controllers)
    detail = chosen if controllers is not None else detail_runs(chosen)
    return [plot_tracking(chosen), plot_errors(chosen),
            *(draw(detail) for draw in _DETAIL.values()), *plot_pressures(detail),
            plot_control(chosen), *([plot_contact(chosen)] if _has_contact(chosen) else [])]


def plot_records(
    records: Sequence[RunLike], out_dir: str | Path, formats: Sequence[str] = ("png", "pdf"),
    controllers: Sequence[str] | None = None,
) -> list[Path]:
    """Draw Figures 6-14 of `records` and save them in `out_dir`.

    Args:
        records: Runs of one robot (e.g. ``hydftc.load_run`` of each record file).
        out_dir: Directory for the files (created if needed).
        formats: File formats, e.g. ("png",) or ("png", "pdf").
        controllers: Whose runs to show (see `figure`).

    Returns:
        The files written, figure by figure, format by format.

    Raises:
        RecordError: If no run is given, the runs are of different robots, or a controller
            of `controllers` has no run.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for plot in all_plots(records, controllers):
        for fmt in formats:
            path = out / f"{plot.stem}.{fmt}"
            written.append(save_figure_atomic(plot.figure, path, DPI))
    return written
