"""The trace's memory is estimated before it is allocated; a run that would not fit is refused."""

import pytest

from hydftc.core.errors import ConfigError
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation import runner as runner_module
from hydftc.simulation.config import load_config
from hydftc.simulation.trace import (
    TRACE_MEMORY_SHARE,
    allocate_trace,
    check_trace_memory,
    trace_bytes,
)


@pytest.mark.parametrize(("n", "records", "samples"), [(2, 11, 51), (3, 7, 100), (1, 1, 1)])
def test_estimate_is_the_allocated_size(n, records, samples):
    trace = allocate_trace(n, records, samples)
    rows, errors = trace_bytes(n, records, samples)
    assert rows + errors == sum(a.nbytes for a in trace)
    assert errors == trace.error.nbytes + trace.error_time.nbytes


def test_check_refuses_above_the_share_only():
    total = sum(trace_bytes(2, 1000, 5000))
    check_trace_memory(2, 1000, 5000, int(total / TRACE_MEMORY_SHARE))  # exactly at the share
    check_trace_memory(2, 1000, 5000, None)  # unknown memory: no check
    with pytest.raises(ConfigError, match=r"^simulation\.duration: the trace would take "
                       r"0\.000472 GB \(1000 record rows: 0\.000352 GB, 5000 controller samples: "
                       r"0\.00012 GB\), more than 0\.5 of the available memory \(0\.0006 GB\); "
                       r"shorten simulation\.duration or raise simulation\.record_period$"):
        check_trace_memory(2, 1000, 5000, 600_000)


def test_long_run_refused_before_allocating(paper_config_path, monkeypatch):
    """1e5 s of the paper scenario needs 47.2 GB: refused on an 8 GB machine, nothing allocated."""
    monkeypatch.setattr(runner_module, "available_memory", lambda: 8_000_000_000)
    calls = []
    monkeypatch.setattr(runner_module, "allocate_trace", lambda *a: calls.append(a))
    scenario = build_scenario(load_config(paper_config_path, {"simulation.duration": 1e5}))
    with pytest.raises(ConfigError, match=r"the trace would take 47\.2 GB \(100000000 record "
                       r"rows: 35\.2 GB, 500000000 controller samples: 12 GB\), more than 0\.5 "
                       r"of the available memory \(8 GB\)"):
        run_closed_loop(scenario, "proposed")
    assert calls == []
