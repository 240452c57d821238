"""Generated kernel sources: traced once, then read from the cache, keyed on their inputs."""

import pytest

from hydftc.compiler import cfuncs
from hydftc.compiler.cfuncs import CACHE_ENV, traced_source


class Tracer:
    """A stand-in trace that counts its calls."""

    def __init__(self, source: str) -> None:
        self.source, self.calls = source, 0

    def __call__(self) -> str:
        self.calls += 1
        return self.source


def test_a_source_is_traced_once_per_inputs(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    trace = Tracer("def kernel(x, out):\n    out[0] = x[0]\n")
    assert traced_source("k", b"inputs", trace) == trace.source
    assert traced_source("k", b"inputs", trace) == trace.source
    assert trace.calls == 1
    other = Tracer("other")
    assert traced_source("k", b"other inputs", other) == "other" and other.calls == 1
    assert traced_source("j", b"inputs", other) == "other" and other.calls == 2  # per kernel
    assert len(list((tmp_path / "kernels" / "traced").glob("*.src"))) == 3
    assert len(cfuncs.cached_kernel_files()) == 3  # `hydftc cache --clear` removes them
    cfuncs.clear_kernel_cache()
    assert traced_source("k", b"inputs", trace) == trace.source and trace.calls == 2


def test_an_edit_of_the_package_traces_again(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    trace = Tracer("source")
    traced_source("k", b"inputs", trace)
    monkeypatch.setattr(cfuncs, "package_digest", lambda: "another package")
    traced_source("k", b"inputs", trace)
    assert trace.calls == 2


def test_an_unwritable_cache_only_costs_the_trace(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("not a directory")
    monkeypatch.setenv(CACHE_ENV, str(blocked))
    trace = Tracer("source")
    assert traced_source("k", b"inputs", trace) == "source"
    assert traced_source("k", b"inputs", trace) == "source"
    assert trace.calls == 2


def test_a_warm_compile_of_a_plant_traces_nothing(leg, quiet_disturbances, monkeypatch):
    from hydftc.actuators import actuator_arrays
    from hydftc.plant import build_plant, compile_plant, kernels

    description = build_plant(leg, actuator_arrays(leg), quiet_disturbances(leg))
    first = compile_plant(description)

    def refuse(params):
        raise AssertionError("traced again")

    monkeypatch.setattr(kernels, "kinematics_source", refuse)
    monkeypatch.setattr(kernels, "derivative_source", refuse)
    second = compile_plant(description)
    assert (second.kinematics, second.derivative) == (first.kinematics, first.derivative)
    with pytest.raises(AssertionError, match="traced again"):
        compile_plant(description._replace(orifice_transition=2.0e4))
