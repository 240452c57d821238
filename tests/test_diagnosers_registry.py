"""The diagnoser registry: entry points, lazy import, did you mean (hydftc.diagnosers.registry)."""

import sys

import pytest

from hydftc.core.errors import RegistryError
from hydftc.diagnosers import Alarm, Diagnoser, DiagnoserRegistry, default_registry
from hydftc.diagnosers.leakage_only import LeakageOnly


class ToyDiagnoser(Diagnoser):
    """Always one alarm at the first sample: a valve bias of the first valve."""

    name = "toy"

    def diagnose(self, measurements):
        return (Alarm(float(measurements.time[0]), "valve_bias", self.robot.valve_actuators[0].name,
                      0.1, 1.0, "", 0.0),)


def test_the_defaults_are_registered_lazily():
    reg = default_registry()
    assert reg.names() == ["leakage_only", "residual_bank"]
    assert isinstance(reg._entries["residual_bank"], str)  # not imported yet
    assert reg.get("leakage_only") is LeakageOnly
    assert reg._entries["leakage_only"] is LeakageOnly  # imported once, kept


def test_a_toy_diagnoser_from_this_module_by_entry_point(leg):
    reg = DiagnoserRegistry()
    reg.register("toy", f"{__name__}:ToyDiagnoser")
    toy = reg.make("toy", leg)
    assert isinstance(toy, ToyDiagnoser) and toy.robot is leg
    assert reg.names() == ["toy"]
    reg.unregister("toy")
    assert reg.names() == []


def test_a_miss_lists_the_names_and_suggests_the_closest():
    reg = default_registry()
    with pytest.raises(RegistryError, match=r"^Unknown diagnoser 'residual_banks'; registered: "
                       r"leakage_only, residual_bank\. Did you mean 'residual_bank'\?$"):
        reg.get("residual_banks")


def test_bad_entries_are_refused():
    reg = DiagnoserRegistry()
    with pytest.raises(RegistryError, match="must be a Python identifier"):
        reg.register("not a name", ToyDiagnoser)
    reg.register("toy", ToyDiagnoser)
    with pytest.raises(RegistryError, match="already registered"):
        reg.register("toy", ToyDiagnoser)
    reg.register("toy", f"{__name__}:ToyDiagnoser", replace=True)
    reg.register("missing", f"{__name__}:Nothing")
    with pytest.raises(RegistryError, match=r"diagnoser 'missing': cannot import"):
        reg.get("missing")
    reg.register("wrong", "sys:path")
    with pytest.raises(RegistryError, match=r"diagnoser 'wrong': 'sys:path' is not a "
                       r"hydftc\.diagnosers\.Diagnoser subclass"):
        reg.get("wrong")
    assert sys.modules[__name__].ToyDiagnoser is ToyDiagnoser
