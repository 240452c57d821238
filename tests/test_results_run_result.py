"""`hydftc.results.run_result`: what `compile_once` prepares is what the runs then use."""

from short_scenarios import PAPER_FIG, SHORT_FIG

from hydftc import build_scenario, load_config, simulate
from hydftc.results.run_result import compile_once, one_sample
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


def test_a_valve_each_run_saves_and_loads_per_valve(tmp_path):
    """A valve each (n_v = 4 > n = 3): valve columns per valve, joint columns per joint."""
    import numpy as np
    from test_simulation import planar3_scenario

    from hydftc import load_run

    run = simulate(planar3_scenario(PAPER_FIG, "planar3_each", "cylinder2a"), "proposed")
    loaded = load_run(run.save(tmp_path / "each.h5"))
    names = ("cylinder1", "cylinder2a", "cylinder2b", "cylinder3")
    assert loaded.actuator_names == run.actuator_names == names
    for field, width in (("position", 3), ("pressure_cap", 4), ("command", 4),
                         ("mismatched_estimate", 3), ("leakage_estimate", 4), ("error", 3)):
        assert getattr(run.trace, field).shape[1] == width, field
        np.testing.assert_array_equal(getattr(loaded.trace, field), getattr(run.trace, field))
    table = loaded.to_pandas()
    assert {f"u[{name}] [V]" for name in names} <= set(table.columns)
    assert {"q[j1] [rad]", "q[j2] [rad]", "q[j3] [rad]"} <= set(table.columns)
    assert "q[cylinder2b] [rad]" not in table.columns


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
