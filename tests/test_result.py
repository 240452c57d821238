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
