"""The hypothesis bank and its windowed fit (hydftc.diagnosers.hypotheses)."""

import numpy as np
import pytest
from diagnosis_runs import SHORT_BANK, short_run

from hydftc.analysis.diagnosis import measurements_of
from hydftc.diagnosers.hypotheses import fit_window
from hydftc.diagnosers.residual_bank import ResidualBank

#: Energy of a synthetic fault over the window, in units of the stated noise's [-].
SNR = 400.0


@pytest.fixture(scope="module")
def analysis(leg):
    bank = ResidualBank(leg, **SHORT_BANK)
    return bank.analyse(measurements_of(short_run(noise=True).trace))


def _window(analysis):
    time = analysis.pipeline.base.time
    w = (time > 0.1)
    scale = np.sqrt(np.mean(analysis.noise[w] ** 2, axis=0))
    return w, scale


def test_the_bank_has_every_catalogue_type_at_every_location(analysis):
    labels = [h.label for h in analysis.hypotheses]
    assert len(labels) == len(set(labels)) == 2 * 5 + 1 + 2 + 2 * 2 * 2
    assert "supply_pressure_drop supply main" in labels
    assert "pressure_sensor knee_cylinder rod (gain)" in labels
    assert {h.fault_type for h in analysis.hypotheses} == {
        "internal_leakage", "external_leakage", "supply_pressure_drop", "valve_gain_loss",
        "valve_bias", "position_sensor", "pressure_sensor"}


def test_synthetic_residuals_along_each_direction_pick_that_hypothesis(analysis):
    """z = theta phi_k + unit noise: the best fit is k (or k's own type and location)."""
    w, scale = _window(analysis)
    rng = np.random.default_rng(1)
    hyps = analysis.hypotheses
    directions = [h.direction[w] / scale for h in hyps]
    nuisance = analysis.nuisance[w] / scale[None, :, None]
    for k, hyp in enumerate(hyps):
        phi = directions[k]
        theta = np.sqrt(SNR * phi.size / np.sum(phi**2))
        if hyp.valve >= 0:  # a gain loss: beyond the gain tolerance the nuisance may take
            theta += 0.15
        theta = min(theta, 0.8 * hyp.upper)  # within the direction's trusted range
        z = theta * phi + rng.normal(size=phi.shape)
        fit = fit_window(z, directions, nuisance, analysis.bounds, hyps)
        best = hyps[int(np.argmax(fit.explained))]
        assert (best.fault_type, best.location) == (hyp.fault_type, hyp.location), hyp.label
        assert fit.explained.max() > 0.9, hyp.label
        if best is hyp:
            assert fit.parameters[k] == pytest.approx(theta, rel=0.1), hyp.label


def test_pure_noise_leaves_nothing_to_detect(analysis):
    w, scale = _window(analysis)
    z = analysis.noise[w] / scale  # the stated noise's own residual: mean square 1 a channel
    fit = fit_window(z, [h.direction[w] / scale for h in analysis.hypotheses],
                     analysis.nuisance[w] / scale[None, :, None], analysis.bounds,
                     analysis.hypotheses)
    np.testing.assert_allclose(fit.unexplained, 1.0, atol=0.1)
    assert (fit.leftover == 0.0).all()  # nothing beyond noise for any hypothesis to explain
