"""Figures 6-14 from records, and the record/plot commands of the CLI."""

import contextlib
import io
from pathlib import Path

import numpy as np
import pytest
from short_scenarios import LEG_CONTACT, PAPER_FIG, SHORT_CONTACT, SHORT_FIG

from hydftc import RecordError, build_scenario, cli, load_config, load_run, simulate
from hydftc.visualisation.plots import (
    all_plots,
    controller_color,
    controller_order,
    plot_errors,
    plot_mismatched,
    plot_records,
    plot_tracking,
)

REPO = Path(__file__).parent.parent
CONFIG = PAPER_FIG
SHORT = SHORT_FIG
STEMS = ["fig06_tracking", "fig07_errors", "fig08_detection", "fig09_leakage",
         "fig10_mismatched", "fig11_matched", "fig12_pressures_hip_cylinder",
         "fig13_pressures_knee_cylinder", "fig14_control"]


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    """Short runs of proposed and bc2, saved and loaded back: [LoadedRun, LoadedRun]."""
    scenario = build_scenario(load_config(CONFIG, SHORT))
    out = tmp_path_factory.mktemp("records")
    return [load_run(simulate(scenario, name).save(out / f"{name}.h5"))
            for name in ("proposed", "bc2")]


def run_main(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("count", [1, 2])
def test_every_figure_is_written(records, tmp_path, count):
    written = plot_records(records[:count], tmp_path, formats=("png",))
    assert [p.name for p in written] == [f"{s}.png" for s in STEMS]
    for path in written:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figures_have_units_legends_and_onsets(records):
    for plot in all_plots(records):
        axes = plot.figure.axes
        panels = 4 if plot.stem[:5] in ("fig09", "fig10", "fig11") else 2
        assert len(axes) == panels, plot.stem  # per joint / actuator (+ estimation error)
        for ax in axes:
            assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel(), plot.stem
            onsets = sorted(line.get_xdata()[0] for line in ax.lines
                            if line.get_linestyle() == "--" and line.get_color() == "0.45")
            assert onsets == [0.15, 0.25], plot.stem
        assert axes[-1].get_xlabel() == "time [s]"
        labels = [t.get_text() for t in plot.figure.legends[0].get_texts()]
        assert any("proposed" in label for label in labels), plot.stem
        # Figures 8-13 show the proposed controller's internals only (as the paper does)
        detail = plot.stem[:5] in ("fig08", "fig09", "fig10", "fig11", "fig12", "fig13")
        assert any("bc2" in label for label in labels) != detail, plot.stem


def test_figures_9_to_11_have_an_estimation_error_panel(records):
    plots = {p.stem: p for p in all_plots(records)}
    for stem in ("fig09_leakage", "fig10_mismatched", "fig11_matched"):
        axes = plots[stem].figure.axes
        assert len(axes) == 4, stem  # per column: estimate and truth, then their difference
        assert "estimation error" in axes[1].get_title()
    ax = plots["fig11_matched"].figure.axes
    assert ax[0].get_ylabel() == r"$x_5$ [kN/s]"
    truth = next(line for line in ax[0].lines if line.get_label() == "x5 (true)")
    assert truth.get_color() == "black" and truth.get_linestyle() == "--"
    np.testing.assert_allclose(truth.get_ydata(), records[0].trace.matched_true[:, 0] * 1e-3)
    diff = ax[1].lines[0]
    np.testing.assert_allclose(diff.get_ydata(), 1e-3 * (records[0].trace.matched_estimate[:, 0]
                                                         - records[0].trace.matched_true[:, 0]))


def _colours(plot):
    return {line.get_label(): line.get_color() for line in plot.figure.axes[0].lines
            if line.get_label() in ("proposed", "bc2")}


def test_colours_and_legend_order_do_not_depend_on_argument_order(records):
    forward, backward = plot_errors(records), plot_errors(records[::-1])
    assert _colours(forward) == _colours(backward) == {"proposed": "C0", "bc2": "C1"}
    for plot in (forward, backward):
        labels = [t.get_text() for t in plot.figure.legends[0].get_texts()]
        assert labels[:2] == ["proposed", "bc2"]
        z = {line.get_label(): line.get_zorder() for line in plot.figure.axes[0].lines}
        assert z["proposed"] > z["bc2"]  # proposed drawn on top
    assert controller_order(["zeta", "bca", "alpha", "proposed"]) == [
        "proposed", "bca", "alpha", "zeta"]
    assert controller_color("mine") == controller_color("mine") not in ("C0", "C1", "C2")


def test_controllers_option_selects_runs(records):
    only = all_plots(records, controllers=["bc2"])
    for plot in only:
        labels = [t.get_text() for t in plot.figure.legends[0].get_texts()]
        assert not any("proposed" in label for label in labels), plot.stem
    with pytest.raises(RecordError, match=r"no run of controller 'bca' among the runs given "
                       r"\(controllers: proposed, bc2\)"):
        all_plots(records, controllers=["bca"])


def test_plot_from_an_in_memory_result():
    result = simulate(build_scenario(load_config(CONFIG, SHORT)), "proposed")
    assert result.path is None
    figure = result.plot("errors")
    np.testing.assert_allclose(figure.axes[0].lines[0].get_ydata(),
                               np.degrees(result.trace.error[:, 0]))
    assert result.plot("pressures_knee_cylinder").axes[0].get_ylabel() == "P [bar]"
    with pytest.raises(RecordError, match=r"figure kind 'fig7' is not one of tracking, errors"):
        result.plot("fig7")


def test_tracking_draws_reference_once_in_degrees(records):
    ax = plot_tracking(records).figure.axes[0]
    labels = [line.get_label() for line in ax.lines]
    assert labels.count("q_d (reference)") == 1
    q = next(line for line in ax.lines if line.get_label() == "proposed")
    np.testing.assert_allclose(q.get_ydata(), np.degrees(records[0].trace.position[:, 0]))


def test_nan_estimates_are_skipped(records):
    trace = records[1].trace
    no_estimate = records[1].replace(
        controller="plain",
        trace=trace._replace(mismatched_estimate=np.full_like(trace.position, np.nan)))
    labels = [line.get_label() for line in
              plot_mismatched([records[0], no_estimate]).figure.axes[0].lines]
    assert "proposed" in labels
    assert not any(label.startswith("plain") for label in labels)


def test_records_of_different_robots_are_rejected(records):
    other = records[1].replace(joint_names=("a", "b"))
    with pytest.raises(RecordError, match="only runs of one robot overlay"):
        plot_records([records[0], other], "unused")


def test_cli_plot(records, tmp_path):
    code, out, err = run_main(["plot", *(str(r.path) for r in records), "--out",
                               str(tmp_path / "figs")])
    assert code == 0, err
    names = {p.name for p in (tmp_path / "figs").iterdir()}
    assert names == {f"{s}.{ext}" for s in STEMS for ext in ("png", "pdf")}
    assert "wrote 18 files" in out
    code, out, err = run_main(["plot", *(str(r.path) for r in records), "--out",
                               str(tmp_path / "one"), "--formats", "png", "--controllers", "bc2"])
    assert code == 0 and "wrote 9 files" in out, err


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["plot", "nowhere.h5", "--out", "x"], "nowhere.h5: no such record file"),
        (["plot", str(CONFIG), "--out", "x"], "paper_fig.toml: not a readable HDF5"),
        (["plot", "a.h5"], "the following arguments are required: --out"),
        (["plot", "a.h5", "--out", "x", "--formats", "gif"], "allowed formats are png"),
    ],
)
def test_cli_plot_bad_input(argv, match, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_main(argv)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("hydftc: error: ") and match in lines[0]
    assert not (tmp_path / "x").exists()


def short_sets():
    """SHORT as --set arguments."""
    argv = ["--set", 'faults=[{actuator="hip_cylinder", onset=0.15, final=1.5e-9}, '
                     '{actuator="knee_cylinder", onset=0.25, final=0.7e-9}]']
    for key, value in SHORT.items():
        if key != "faults":
            argv += ["--set", f"{key}={value}"]
    return argv


def test_cli_figures_and_compare_out(tmp_path):
    code, out, err = run_main(["figures", str(CONFIG), "--controllers", "proposed,bc2",
                               "--jobs", "2", "--out", str(tmp_path / "figs"), *short_sets()])
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == [f"{s}.png" for s in STEMS]
    code, out, err = run_main(["compare", str(CONFIG), "--controllers", "bca", "--jobs", "1",
                               "--out", str(tmp_path / "rec"), *short_sets()])
    assert code == 0, err
    assert load_run(tmp_path / "rec" / "bca.h5").controller == "bca"


def test_cli_figures_bad_config(tmp_path):
    code, _, err = run_main(["figures", str(tmp_path / "none.toml"), "--out", str(tmp_path)])
    assert code == 2 and "cannot read configuration" in err and len(err.splitlines()) == 1


def test_cli_run_out(tmp_path):
    argv = ["run", str(CONFIG), "--controller", "bc2", "--out", str(tmp_path / "rec"),
            *short_sets()]
    code, out, err = run_main(argv)
    assert code == 0, err
    assert f"wrote {tmp_path / 'rec' / 'bc2.h5'}" in out
    loaded = load_run(tmp_path / "rec" / "bc2.h5")
    assert loaded.controller == "bc2" and loaded.config["simulation"]["duration"] == 0.4
    assert loaded.stored_metrics["detection"]["hip_cylinder"]["onset"] == 0.15


def test_contact_figure_only_for_runs_with_contact(records):
    from hydftc.visualisation.plots import figure_kinds, plot_contact

    assert "contact" not in figure_kinds(records)
    run = simulate(build_scenario(load_config(LEG_CONTACT, SHORT_CONTACT)), "bc2")
    assert figure_kinds([run])[-1] == "contact"
    plot = plot_contact([run])
    axes = plot.figure.axes
    assert plot.stem == "contact_forces" and len(axes) == 3
    assert axes[2].get_title() == "contact 1 (plane at foot): F_z"
    (line,) = axes[2].get_lines()
    np.testing.assert_array_equal(line.get_ydata(), run.trace.contact_force[:, 2])
