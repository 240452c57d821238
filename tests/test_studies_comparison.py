"""Comparisons of controllers called from Python (hydftc.studies.comparison)."""

import json

import pytest
from command_line import CONFIG, TINY

from hydftc import load_config
from hydftc.actuators.end_stop import EndStopEvent
from hydftc.analysis.metrics import RunMetrics
from hydftc.cli.args import parse_overrides
from hydftc.core.errors import ConfigError
from hydftc.simulation import build_scenario
from hydftc.studies import comparison

OVERRIDES = parse_overrides(TINY[1::2])  # the 0.3 s scenario of the command-line tests


@pytest.fixture(scope="module")
def tiny_config():
    """The 0.3 s scenario, resolved."""
    return load_config(CONFIG, OVERRIDES)


def test_default_jobs_one_process_per_run_unless_one_core():
    assert comparison.default_jobs(3, cpus=2) == 3  # shared cores: 1.5 run times, not 2 rounds
    assert comparison.default_jobs(3, cpus=8) == 3
    assert comparison.default_jobs(3, cpus=1) == 1  # the serial path, in-process
    assert comparison.default_jobs(1, cpus=4) == 1


def test_run_all_builds_its_scenario_once(monkeypatch):
    built = []

    def counted(config, robot=None):
        built.append(config["robot"]["urdf"])
        return build_scenario(config, robot)

    monkeypatch.setattr(comparison, "build_scenario", counted)
    monkeypatch.setattr(comparison, "run_scenario", lambda scenario, name, backend: name)
    results = comparison.run_all(load_config(CONFIG), ["proposed", "bc2", "bca"], jobs=1)
    assert results == {"proposed": "proposed", "bc2": "bc2", "bca": "bca"}
    assert len(built) == 1


def test_progress_bars_name_the_runs_and_the_variant(tiny_config, capsys):
    comparison.run_all(tiny_config, ["proposed", "bc2"], jobs=1, progress=True,
                       label="[2/5] period 1 ms")
    err = capsys.readouterr().err
    assert "[2/5] period 1 ms: proposed, bc2 (0.3 s simulated, 1 process)" in err
    assert "2/2" in err and "bc2 done in" in err
    comparison.run_all(tiny_config, ["proposed"], jobs=1, progress=False)
    assert capsys.readouterr().err == ""


def test_run_all_saves_records_and_matches_a_single_run(tiny_config, tmp_path):
    results = comparison.run_all(tiny_config, ["bc2", "proposed"], jobs=1, progress=False,
                                 out=tmp_path)
    assert list(results) == ["bc2", "proposed"]  # the order asked for
    assert all(isinstance(m, RunMetrics) for m in results.values())
    for name in results:
        assert comparison.record_path(tmp_path, name) == tmp_path / f"{name}.h5"
        assert (tmp_path / f"{name}.h5").is_file()
    single = comparison.run_controller(tiny_config, "bc2").to_dict()
    assert single["faulty"] == results["bc2"].to_dict()["faulty"]  # same numbers, same loop


def test_comparison_json_document(tiny_config, tmp_path, monkeypatch):
    results = comparison.run_all(tiny_config, ["bc2"], jobs=1, progress=False)
    document = comparison.comparison_json(tiny_config, results)
    assert set(document) == {"config", "hydftc_version", "controllers", "orderings",
                             "ratio_range"}
    assert document["ratio_range"] is None and document["orderings"] == []  # not the paper's
    monkeypatch.setattr(comparison, "is_paper_scenario", lambda config: True)
    as_paper = comparison.comparison_json(tiny_config, results)
    assert as_paper["ratio_range"] is not None  # one controller: no ordering claim applies
    path = tmp_path / "doc.json"
    comparison.write_json(str(path), document)
    assert json.loads(path.read_text())["controllers"]["bc2"]["faulty"]["joint1"]["rmse"] >= 0


def test_reproduce_writes_the_document_and_its_json(tmp_path):
    out, doc = tmp_path / "reproduction.md", tmp_path / "reproduction.json"
    results = comparison.reproduce(CONFIG, str(out), overrides=OVERRIDES, json_path=str(doc),
                                   jobs=1, progress=False)
    assert list(results) == ["proposed", "bc2", "bca"]
    assert f"hydftc reproduce {CONFIG} --out {out}" in out.read_text()
    document = json.loads(doc.read_text())
    assert list(document["controllers"]) == ["proposed", "bc2", "bca"]
    assert "beyond" in document and "sensitivity" not in document


def test_run_and_plot_draws_the_figures_of_fresh_runs(tiny_config, tmp_path):
    written = comparison.run_and_plot(tiny_config, ["proposed"], tmp_path / "fig",
                                      formats=("png",), jobs=1, progress=False)
    assert written and all(p.parent == tmp_path / "fig" and p.suffix == ".png" for p in written)
    assert all(p.is_file() for p in written)


def test_load_experiments(tmp_path):
    path = tmp_path / "sens.toml"
    path.write_text('[[experiment]]\ntitle = "period 1 ms"\n'
                    'set = {"simulation.controller_period" = 1e-3}\n')
    assert comparison.load_experiments(str(path)) == {
        "period 1 ms": {"simulation.controller_period": 1e-3}}
    path.write_text('[[experiment]]\ntitle = "x"\n')
    with pytest.raises(ConfigError, match=r"experiment\[0\] must have exactly the keys"):
        comparison.load_experiments(str(path))


def test_non_utf8_sensitivity_file_is_one_line(tmp_path):
    path = tmp_path / "sens.toml"
    path.write_bytes(b"[[experiment]]\ntitle = \"\xe9\"\n")
    with pytest.raises(ConfigError, match=r"sens\.toml: sensitivity experiments is not UTF-8 text"):
        comparison.load_experiments(str(path))


def test_end_stop_contacts_are_one_warning_line(capsys):
    comparison.warn_end_stops("bc2", [])
    assert capsys.readouterr().err == ""
    events = [EndStopEvent("knee_cylinder", "extended", 1.0, 0.01, 1e-4),
              EndStopEvent("hip_cylinder", "retracted", 1.2, 0.02, 3e-4)]
    comparison.warn_end_stops("bc2", events)
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("hydftc: warning: bc2: 2 end-stop contact(s): first 'knee_cylinder' "
                           "extended at t = 1.000000 s, deepest 'hip_cylinder' retracted 0.0003")
