"""Every registered controller passes the conformance checker; the checker catches violations."""

import numpy as np
import pytest

from hydftc.controllers import (
    ConformanceError,
    Controller,
    ControllerRegistry,
    Estimates,
    check_controller,
    registry,
)
from hydftc.controllers.builtin import bc2
from hydftc.core.errors import HydftcError


@pytest.fixture(scope="module")
def context(paper_context):
    return paper_context


@pytest.mark.parametrize("name", registry.names())
def test_registered_controller_conforms(name, context):
    check_controller(name, context)


class Hold(Controller):
    """Configurable misbehaving controller."""

    def __init__(self, context, output=None, estimates=None, stateful=False):
        self.n = context.robot.n
        self.output = output
        self._estimates = estimates
        self.stateful = stateful
        self.calls = 0

    def reset(self):
        if not self.stateful:
            self.calls = 0

    def step(self, t, q, p1, p2):
        self.calls += 1
        if self.output is not None:
            return self.output(self.n)
        return np.full(self.n, 0.1 * self.calls)

    def estimates(self):
        return self._estimates(self.n) if self._estimates else None


def registry_with(**factories):
    reg = ControllerRegistry()
    for name, factory in factories.items():
        reg.register(name, factory)
    return reg


@pytest.mark.parametrize(
    ("factory", "pattern"),
    [
        (lambda c: object(), r"'bad': factory returned object, not a hydftc\.controllers"),
        (lambda c: Hold(c, output=lambda n: [0.0] * n), r"returned list, not a numpy array"),
        (lambda c: Hold(c, output=lambda n: np.zeros(n + 1)),
         r"step at sample 0 \(t = 0 s\) returned shape \(3,\); expected \(2,\)"),
        (lambda c: Hold(c, output=lambda n: np.zeros(n, dtype=int)), r"dtype int64; expected"),
        (lambda c: Hold(c, output=lambda n: np.full(n, np.nan)), r"non-finite command"),
        (lambda c: Hold(c, stateful=True),
         r"after reset\(\) the first output is \[2\.1, 2\.1\], before it was \[0\.1, 0\.1\]"),
        (lambda c: Hold(c, estimates=lambda n: (np.zeros(n),) * 4),
         r"estimates\(\) before the first sample returned tuple; expected None or"),
        (lambda c: Hold(c, estimates=lambda n: Estimates(
            np.zeros(n), np.zeros(n), np.zeros(n + 1), np.zeros(n))),
         r"field 'leakage' is ndarray of shape \(3,\); expected a float array of shape \(2,\)"),
        (lambda c: Hold(c, estimates=lambda n: Estimates(*(np.full(n, 0.5),) * 4)),
         r"switch \[0\.5, 0\.5\] is not 0/1"),
    ],
)
def test_checker_catches(context, factory, pattern):
    with pytest.raises(ConformanceError, match=pattern) as info:
        check_controller("bad", context, registry_with(bad=factory))
    assert isinstance(info.value, HydftcError) and isinstance(info.value, AssertionError)


def test_checker_catches_compiled_state_mismatch(context):
    """compiled() must expose the very state that step() advances."""

    class Detached(Controller):
        def __init__(self, ctx):
            self.inner = bc2(ctx)
            self.other = bc2(ctx)
            self.other.step(0.0, *[np.array(a) for a in ([-0.2, 1.4], [9e6, 9e6], [5e6, 5e6])])

        def reset(self):
            self.inner.reset()

        def step(self, t, q, p1, p2):
            return self.inner.step(t, q, p1, p2)

        def compiled(self):
            return self.other.compiled()  # a law already started elsewhere

    with pytest.raises(ConformanceError, match=r"the compiled kernel on compiled\(\) gives"):
        check_controller("detached", context, registry_with(detached=Detached))


def test_python_controller_without_estimates_conforms(context):
    check_controller("hold", context, registry_with(hold=lambda c: Hold(c)))
