"""What a controller is (`hydftc.controllers.base`): the abstract law and its named results."""

import numpy as np
import pytest

from hydftc.controllers.base import Controller, ControllerContext, Estimates


class Zero(Controller):
    """The smallest complete controller: zero voltage, no estimates."""

    def reset(self) -> None:
        self.samples = 0

    def step(self, t, q, p1, p2):
        self.samples += 1
        return np.zeros_like(q)


def test_a_controller_must_implement_reset_and_step():
    with pytest.raises(TypeError, match="abstract"):
        Controller()  # type: ignore[abstract]

    class NoStep(Controller):
        def reset(self) -> None:
            pass

    with pytest.raises(TypeError, match="step"):
        NoStep()  # type: ignore[abstract]


def test_defaults_are_no_estimates_and_the_python_loop():
    law = Zero()
    law.reset()
    assert law.estimates() is None and law.compiled() is None
    np.testing.assert_array_equal(law.step(0.0, np.ones(2), np.ones(2), np.ones(2)), [0.0, 0.0])
    assert law.samples == 1


def test_context_valves_default_to_none():
    context = ControllerContext(robot=None, model=None, reference=None, period=1e-3,
                                settings={})  # type: ignore[arg-type]
    assert context.valves is None and context.period == 1e-3
    assert ControllerContext._fields == ("robot", "model", "reference", "period", "settings",
                                         "valves")


def test_estimates_are_named():
    estimates = Estimates(*(np.full(2, float(k)) for k in range(4)))
    assert estimates.mismatched[0] == 0.0 and estimates.matched[0] == 1.0
    assert estimates.leakage[0] == 2.0 and estimates.switch[0] == 3.0
