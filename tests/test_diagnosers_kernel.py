"""A user's diagnoser in the compiled loop, by address (`DiagnoserKernel`), and what it sees.

The toy diagnoser below is registered from this test module, which the loop's disk cache does
not cover: it runs by address. It folds everything it receives into its alarm row, so that
replaying the recorded measurements into the same cfunc, with no plant, no state and no fault
anywhere in the process's arguments, reproduces the loop's alarm stream bit for bit: its output
is a function of the measurements alone.
"""

import ctypes

import numba
import numpy as np
import pytest

from hydftc.core.errors import ConfigError
from hydftc.diagnosers import Diagnoser, DiagnoserRegistry, Measurements
from hydftc.diagnosers.alarms import ALARM_SIZE, type_code
from hydftc.diagnosers.kernel import DIAGNOSER_SIGNATURE, DiagnoserKernel, kernel_diagnoser
from hydftc.diagnosers.registry import default_registry
from hydftc.simulation.config import load_config
from hydftc.simulation.runner import run_closed_loop
from hydftc.simulation.setup import build_scenario

UNKNOWN = float(type_code("unknown"))


@numba.cfunc(DIAGNOSER_SIGNATURE, cache=True)
def toy_step(t, n, n_v, q, p1, p2, u, supply, switch, alarm, memory):
    """memory: [sum of q, sum of p1 - p2, sum of u, samples]; the alarm row reports them."""
    for j in range(n):
        memory[0] += q[j]
    for i in range(n_v):
        memory[1] += p1[i] - p2[i]
        memory[2] += u[i] * (1.0 if supply[i] != supply[i] else 2.0)  # NaN: no sensor
    memory[3] += 1.0
    alarm[0] = t
    alarm[1] = memory[4]  # the type code given at construction
    alarm[2] = 0.0
    alarm[4] = memory[0]
    alarm[5] = memory[1]
    alarm[8] = memory[2] + switch[0]


class Toy(Diagnoser):
    """Sums of what it sees, as an alarm of unknown type."""

    name = "toy"
    description = "test: sums of its inputs"

    def diagnose(self, measurements: Measurements):
        return ()

    def compiled(self, context):
        return DiagnoserKernel(toy_step, np.array([0.0, 0.0, 0.0, 0.0, UNKNOWN]))


class Offline(Toy):
    """A diagnoser without a compiled form."""

    def compiled(self, context):
        return None


def _registry():
    reg = default_registry()
    reg.register("toy", Toy)
    reg.register("offline", Offline)
    return reg


SHORT = {"simulation.duration": 0.1, "simulation.record_period": 2.0e-4,
         "metrics.healthy_window": [0.0, 0.05], "metrics.faulty_window": [0.05, 0.1],
         "noise.pressure_std": 2.0e4, "noise.position_std": 1.0e-4}


@pytest.fixture(scope="module")
def toy_run(paper_config_path):
    config = load_config(paper_config_path, {**SHORT, "diagnosis.diagnoser": "toy"})
    scenario = build_scenario(config)
    return scenario, run_closed_loop(scenario, "proposed", diagnosers=_registry())


def _replay(trace) -> np.ndarray:
    """The toy's alarm rows from the recorded measurements alone, through ctypes."""
    memory = np.array([0.0, 0.0, 0.0, 0.0, UNKNOWN])
    rows = np.full((trace.time.size, ALARM_SIZE), np.nan)
    pointer = ctypes.POINTER(ctypes.c_double)
    supply = np.full(trace.command.shape[1], np.nan)
    for r, t in enumerate(trace.time):
        arrays = [np.ascontiguousarray(a[r]) for a in (
            trace.measured_position, trace.measured_pressure_cap, trace.measured_pressure_rod,
            trace.command)] + [supply, np.ascontiguousarray(trace.switch[r]), rows[r], memory]
        toy_step.ctypes(float(t), arrays[0].size, arrays[1].size,
                        *(a.ctypes.data_as(pointer) for a in arrays))
    return rows


def test_a_users_diagnoser_runs_in_the_compiled_loop_on_the_measurements_alone(toy_run):
    scenario, out = toy_run
    assert out.backend == "compiled"
    trace = out.trace
    assert np.isfinite(trace.alarm[:, [0, 1, 2, 4, 5, 8]]).all()
    assert trace.alarm[-1, 0] == pytest.approx(trace.time[-1])
    np.testing.assert_array_equal(_replay(trace), trace.alarm)  # bit for bit, no truth
    # the truth differs from what it saw (noise): a diagnoser reading the state would differ
    assert not np.array_equal(trace.measured_pressure_cap, trace.pressure_cap)


def test_the_diagnoser_changes_nothing_the_law_computes(toy_run, paper_config_path):
    scenario, out = toy_run
    plain = run_closed_loop(build_scenario(load_config(paper_config_path, SHORT)), "proposed")
    np.testing.assert_array_equal(plain.trace.error, out.trace.error)
    np.testing.assert_array_equal(plain.trace.command, out.trace.command)


def test_an_unknown_diagnoser_lists_the_registered_ones(paper_config_path):
    config = load_config(paper_config_path, {**SHORT, "diagnosis.diagnoser": "leakage_onyl"})
    with pytest.raises(ConfigError, match=r"diagnosis\.diagnoser: Unknown diagnoser "
                       r"'leakage_onyl'; registered: .*leakage_only.*Did you mean 'leakage_only'"):
        run_closed_loop(build_scenario(config), "bc2", diagnosers=_registry())


def test_a_diagnoser_without_a_compiled_form_says_where_it_runs(paper_config_path):
    config = load_config(paper_config_path, {**SHORT, "diagnosis.diagnoser": "offline"})
    with pytest.raises(ConfigError, match=r"diagnosis\.diagnoser = 'offline' runs on recorded "
                       r"runs only"):
        run_closed_loop(build_scenario(config), "bc2", diagnosers=_registry())


def test_a_kernel_of_another_signature_or_memory_is_refused():
    with pytest.raises(ConfigError, match=r"where: DiagnoserKernel\.step must be a numba cfunc "
                       r"of DIAGNOSER_SIGNATURE"):
        kernel_diagnoser(DiagnoserKernel(len, np.zeros(1)), 2, "where")
    with pytest.raises(ConfigError, match=r"DiagnoserKernel\.memory must be a writeable, "
                       r"C-contiguous 1-D float64 array, got ndarray int64"):
        kernel_diagnoser(DiagnoserKernel(toy_step, np.zeros(2, dtype=np.int64)), 2, "where")
    assert isinstance(DiagnoserRegistry().names(), list)
