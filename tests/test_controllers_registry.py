"""Controller registry: lookup errors, registration, plugins, and a user-defined controller."""

import importlib
from importlib.metadata import EntryPoint

import numpy as np
import pytest

from hydftc.controllers import Controller, ControllerRegistry, default_registry
from hydftc.controllers.builtin import bc2, proposed
from hydftc.core.errors import RegistryError
from hydftc.scenario import reference_at
from hydftc.simulation import build_scenario, run_closed_loop
from hydftc.simulation.config import load_config

# The package attribute `hydftc.controllers.registry` is the registry object, not the module.
registry_module = importlib.import_module("hydftc.controllers.registry")


def test_builtin_names():
    assert default_registry().names() == ["bc2", "bca", "composite", "diagnose_accommodate",
                                          "proposed"]


def test_unknown_name_suggests():
    reg = default_registry()
    with pytest.raises(
        RegistryError,
        match=(r"^Unknown controller 'bc3'; registered: bc2, bca, composite, "
               r"diagnose_accommodate, proposed\. "
               r"Did you mean 'bc2'\?$"),
    ):
        reg.factory("bc3")
    with pytest.raises(RegistryError,
                       match=r"registered: bc2, bca, composite, diagnose_accommodate, proposed\.$"):
        reg.factory("zzzzzz")
    with pytest.raises(KeyError):  # RegistryError is also a KeyError
        reg.factory("bc3")


def test_register_callable_and_string():
    reg = ControllerRegistry()
    reg.register("mine", proposed)
    reg.register("lazy", "hydftc.controllers.builtin:bc2")
    assert reg.factory("mine") is proposed
    assert reg.factory("lazy") is bc2
    assert reg.names() == ["lazy", "mine"]


def test_duplicate_and_bad_names():
    reg = default_registry()
    with pytest.raises(RegistryError, match=r"controller 'bc2' is already registered \(use "
                                            r"replace=True\)"):
        reg.register("bc2", proposed)
    reg.register("bc2", proposed, replace=True)
    assert reg.factory("bc2") is proposed
    with pytest.raises(RegistryError, match=r"name 'my-law' must be a Python identifier"):
        reg.register("my-law", proposed)


def test_unimportable_entry():
    reg = ControllerRegistry()
    reg.register("ghost", "hydftc.controllers.nowhere:make")
    with pytest.raises(RegistryError, match=r"controller 'ghost': cannot import "
                                            r"'hydftc.controllers.nowhere:make' \(No module"):
        reg.factory("ghost")
    reg.register("ghost2", "hydftc.controllers.builtin:nothing")
    with pytest.raises(RegistryError, match=r"cannot import 'hydftc.controllers.builtin:nothing'"):
        reg.factory("ghost2")


def test_entry_point_plugins(monkeypatch):
    calls = []

    def fake_entry_points(group):
        calls.append(group)
        return [
            EntryPoint("plugin_law", "hydftc.controllers.builtin:bca", group),
            EntryPoint("bc2", "hydftc.controllers.builtin:proposed", group),  # cannot shadow
        ]

    monkeypatch.setattr(importlib.import_module("hydftc.core.registry"), "entry_points",
                        fake_entry_points)  # the registries share their discovery
    reg = default_registry()
    assert reg.names() == ["bc2", "bca", "composite", "diagnose_accommodate", "plugin_law",
                           "proposed"]
    assert calls == ["hydftc.controllers"]
    from hydftc.controllers.builtin import bca

    assert reg.factory("plugin_law") is bca
    assert reg.factory("bc2") is bc2
    reg.names()
    assert calls == ["hydftc.controllers"]  # plugins are discovered once


def test_factory_returning_wrong_type():
    reg = ControllerRegistry()
    reg.register("wrong", lambda context: "not a controller")
    with pytest.raises(RegistryError, match=r"factory of controller 'wrong' returned str, not a "
                                            r"hydftc.controllers.Controller"):
        reg.make("wrong", None)


class ValvePD(Controller):
    """u = J_a (kp (q_d - q) + kd (q_d_dot - q_dot_fd)): a user law, Python only."""

    KP = 20.0  # [V/m]
    KD = 0.5  # [V s/m]

    def __init__(self, context):
        self.robot = context.robot
        self.reference = context.reference
        self.period = context.period
        n = self.robot.n
        self.qd = np.zeros((3, n))
        self.reset()

    def reset(self):
        self.last_q = None

    def step(self, t, q, p1, p2):
        reference_at(self.reference, t, *self.qd)
        rate = np.zeros_like(q) if self.last_q is None else (q - self.last_q) / self.period
        self.last_q = q.copy()
        ja = self.robot.valve_jacobian(q)
        return ja @ (self.KP * (self.qd[0] - q) + self.KD * (self.qd[1] - rate)) * 1e3


def test_user_controller_runs_in_python_loop(paper_config_path):
    config = load_config(paper_config_path, {
        "simulation.duration": 0.1, "metrics.healthy_window": [0.0, 0.05],
        "metrics.faulty_window": [0.05, 0.1],
    })
    reg = default_registry()
    reg.register("valve_pd", ValvePD)
    result = run_closed_loop(build_scenario(config), "valve_pd", backend="python", registry=reg)
    assert result.backend == "python"
    trace = result.trace
    assert np.all(np.isfinite(trace.error)) and trace.error.shape == (500, 2)
    assert np.all(np.isnan(trace.leakage_estimate))  # no estimates recorded
    assert np.max(np.abs(trace.error)) < np.deg2rad(10.0)
    # The compiled backend falls back to Python for a controller without a compiled law.
    again = run_closed_loop(build_scenario(config), "valve_pd", registry=reg)
    assert again.backend == "python"
    np.testing.assert_array_equal(again.trace.error, trace.error)
