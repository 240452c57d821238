"""`hydftc.result`: what `compile_once` prepares is what the runs then use."""

from short_scenarios import PAPER_FIG, SHORT_FIG

from hydftc import build_scenario, load_config, simulate
from hydftc.result import compile_once, one_sample
from hydftc.simulation.closed_loop import run_compiled


def test_compile_once_loads_the_code_of_the_full_run():
    scenario = build_scenario(load_config(PAPER_FIG, SHORT_FIG))
    short = one_sample(scenario)
    period = scenario.config["simulation"]["controller_period"]
    assert short.config["simulation"]["duration"] == period
    assert scenario.config["simulation"]["duration"] == SHORT_FIG["simulation.duration"]
    assert short.plant is scenario.plant and short.robot is scenario.robot
    compile_once([scenario], ["proposed", "bca"])
    loaded = dict(run_compiled.overloads)
    result = simulate(scenario, "bca")
    assert dict(run_compiled.overloads) == loaded  # no new signature: nothing compiled or loaded
    samples = round(SHORT_FIG["simulation.duration"] / period)
    assert result.trace.time.shape[0] == (samples - 1) // round(
        scenario.config["simulation"]["record_period"] / period) + 1


def test_a_twin_cylinder_run_saves_and_loads_per_valve(tmp_path):
    """A valve group's record: per-valve columns named by the valve, read back unchanged."""
    import numpy as np
    from test_simulation import planar3_scenario

    from hydftc import load_run

    run = simulate(planar3_scenario(PAPER_FIG, "planar3_twin", "valve2"), "proposed")
    loaded = load_run(run.save(tmp_path / "twin.h5"))
    assert loaded.actuator_names == run.actuator_names == ("cylinder1", "valve2", "cylinder3")
    for field in ("pressure_cap", "command", "leakage_estimate"):
        np.testing.assert_array_equal(getattr(loaded.trace, field), getattr(run.trace, field))
    assert loaded.to_pandas().filter(like="valve2").shape[1] > 0  # columns named by the valve
