"""The section "beyond the paper": scenario list, plumbing (fake runs), Markdown and JSON."""

from pathlib import Path

import pytest

from hydftc.analysis.beyond import CANDIDATE, beyond_json, beyond_the_paper, load_beyond
from hydftc.analysis.metrics import FaultFigures, RunMetrics, TransientPeak, WindowStats
from hydftc.analysis.report import beyond_section
from hydftc.core.errors import ConfigError
from hydftc.simulation.config import load_config

REPO = Path(__file__).parent.parent


def fake_metrics(scale: float) -> RunMetrics:
    window = tuple(WindowStats(scale, scale, scale, scale, 10) for _ in range(2))
    faults = FaultFigures((), (), (TransientPeak("hip_cylinder", 15.0, (scale, scale)),))
    return RunMetrics(window, window, faults)


def fake_run(config, names):
    """bc2 and bca worse than proposed, the candidate best."""
    scale = {"proposed": 1.0, "bc2": 1.0, "bca": 2.0, CANDIDATE: 0.5}
    return {n: fake_metrics(scale[n]) for n in names}


def test_sensitivity_file_lists_the_beyond_scenarios():
    entries = load_beyond(REPO / "configs" / "paper_sensitivity.toml")
    assert [p.name for _, p in entries] == ["paper_fig.toml", "paper_step.toml"]
    assert all(p.exists() for _, p in entries)


def test_malformed_entry(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[[beyond]]\ntitle = "x"\n')
    with pytest.raises(ConfigError, match=r"beyond\[0\] must have exactly the keys"):
        load_beyond(path)


def test_section_checks_each_scenario():
    config = load_config(REPO / "configs" / "paper_tables.toml")
    paper = fake_run(config, ["proposed", "bc2", "bca"])
    step = [("Abrupt", REPO / "configs" / "paper_step.toml")]
    section = beyond_the_paper(config, paper, "configs/paper_tables.toml", step, fake_run)
    assert [s.title for s in section.scenarios] == [
        "Tables 3-6 scenario (configs/paper_tables.toml)", "Abrupt"]
    assert all(c.passed for s in section.scenarios for c in s.checks)
    text = "\n\n".join(beyond_section(section))
    assert text.count("18/18 target checks pass.") == 2  # 8 + 8 + one onset x 2 joints
    assert "![Tracking errors of the four controllers](figures/beyond/fig07_errors.png)" in text
    doc = beyond_json(section)
    assert set(doc["Abrupt"]["controllers"]) == {"proposed", "bc2", "bca", CANDIDATE}
    assert len(doc["Abrupt"]["targets"]) == 18
