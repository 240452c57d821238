"""hydftc calibrate: drawn references, thresholds and gains on short leg runs, error paths."""

import contextlib
import io
from pathlib import Path

import numpy as np
import pytest

from hydftc import cli
from hydftc.core.errors import ConfigError, SimulationError
from hydftc.simulation.config import load_config
from hydftc.studies.calibration import (
    calibrate,
    fault_run,
    fragment_text,
    watchable,
    write_fragment,
)

REPO = Path(__file__).parent.parent
PAPER_TABLES = REPO / "configs" / "paper_tables.toml"
PAPER_THRESHOLD = 2e4  # [N/s] the paper's rho: above the leg's healthy residual (A16)
PAPER_GAIN = 1e-28  # [m^6/(N^2 Pa s)] the paper's Gamma, ~1 1/s on the leg (A48)


def short_leg(tmp_path: Path, **replace: str) -> Path:
    """configs/paper_tables.toml with an absolute robot path and a 1 s start-up window."""
    text = PAPER_TABLES.read_text().replace(
        '"../robots/hyq_leg.urdf"', f'"{(REPO / "robots" / "hyq_leg.urdf").resolve()}"'
    ).replace("detection_ignore_until = 5.0", "detection_ignore_until = 1.0")
    for old, new in replace.items():
        text = text.replace(old, new)
    path = tmp_path / "leg.toml"
    path.write_text(text)
    return path


def test_a_fault_run_counts_the_alarms_of_every_valve():
    """An alarm on another valve, or on the faulty one before the onset, is a false alarm."""
    time = np.arange(6) * 0.1  # [s]
    switch = np.zeros((6, 3))
    switch[4:, 0] = 1.0  # the faulty valve, after the onset at 0.25 s
    switch[5, 2] = 1.0  # another valve: the crane's tilt motor on a lift leak
    run = fault_run("lift", 0, time, switch, 0.25)
    assert run.delay == pytest.approx(0.15) and list(run.false_alarms) == [False, False, True]
    switch[1, 0] = 1.0  # the faulty valve before its onset
    assert list(fault_run("lift", 0, time, switch, 0.25).false_alarms) == [True, False, True]
    assert fault_run("lift", 1, time, np.zeros((6, 3)), 0.25).delay is None


@pytest.fixture(scope="module")
def leg_calibration(tmp_path_factory):
    return calibrate(short_leg(tmp_path_factory.mktemp("cal")), runs=2, margin=3.0,
                     validation_runs=1)


def test_leg_calibration(leg_calibration):
    cal = leg_calibration
    assert cal.actuators == ("hip_cylinder", "knee_cylinder")
    np.testing.assert_allclose(cal.thresholds, 3.0 * cal.residual_max, rtol=1e-15)
    assert np.all(cal.residual_max > 0.0) and np.all(cal.thresholds < PAPER_THRESHOLD)
    # the rule gives the paper's order of magnitude on the paper's robot (A48)
    assert np.all((cal.gains > 0.2 * PAPER_GAIN) & (cal.gains < 5.0 * PAPER_GAIN))
    assert list(cal.false_alarms) == [0.0, 0.0]
    assert cal.fault_runs == 2 and cal.fault_run_alarms.shape == (2,)
    assert set(cal.delays) == {"hip_cylinder", "knee_cylinder"}
    assert all(d is not None and 0.0 <= d < 1.0 for d in cal.delays.values())  # [s]


def test_fragment_is_included_by_the_scenario(leg_calibration, tmp_path):
    write_fragment(leg_calibration, tmp_path / "cal.toml")
    text = fragment_text(leg_calibration)
    assert "hip_cylinder [N/s], knee_cylinder [N/s]" in text
    scenario = short_leg(tmp_path)
    scenario.write_text('include = ["cal.toml"]\n' + scenario.read_text())
    ctl = load_config(scenario)["controller"]
    np.testing.assert_allclose(ctl["detection_threshold"], leg_calibration.thresholds, rtol=1e-5)
    np.testing.assert_allclose(ctl["identifier_gain"], leg_calibration.gains, rtol=1e-5)


def test_diverging_healthy_run_names_the_run(tmp_path):
    path = short_leg(tmp_path, **{"[simulation]": "[simulation]\npressure_tolerance = 1.0"})
    with pytest.raises(SimulationError, match=r"healthy calibration run 0 \(seed 0\) diverged: "
                                              r".*(hip|knee)_cylinder"):
        calibrate(path, runs=1, validation_runs=1)


def test_actuator_the_detector_cannot_watch():
    with pytest.raises(ConfigError, match=r"^leg\.toml: actuator knee: largest healthy \|x5_hat\| "
                                          r"is 0\.0; the detector cannot watch it"):
        watchable("leg.toml", ("hip", "knee"), np.array([3e3, 0.0]), np.array([1e28, 1e28]))
    with pytest.raises(ConfigError, match=r"actuator hip: mean f3\^2 is nan"):
        watchable("leg.toml", ("hip", "knee"), np.array([3e3, 3e3]), np.array([np.nan, 1e28]))


@pytest.mark.parametrize(("argv", "match"), [
    (["--runs", "0"], "--runs: '0' must be an integer >= 1"),
    (["--margin", "0.5"], "--margin: '0.5' must be a number > 1"),
])
def test_cli_bad_arguments(argv, match):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(["calibrate", str(PAPER_TABLES), *argv])
    assert code != 0
    lines = err.getvalue().strip().splitlines()
    assert len(lines) == 1 and match in lines[0], err.getvalue()


def test_calibrate_rejects_bad_counts():
    with pytest.raises(ConfigError, match=r"--runs = 0 is out of range"):
        calibrate(PAPER_TABLES, runs=0)
    with pytest.raises(ConfigError, match=r"--margin = 1.0 is out of range"):
        calibrate(PAPER_TABLES, margin=1.0)
