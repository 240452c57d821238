"""A study's diagnosers (hydftc.studies.sweep.diagnosis): checked names and parameters, and
their verdicts on a recorded run."""

import pytest
from diagnosis_runs import SHORT_BANK, leak, short_run

from hydftc.core.errors import ConfigError
from hydftc.studies.sweep.diagnosis import check_diagnosers, diagnose_run


def test_an_unknown_diagnoser_lists_the_known_ones():
    with pytest.raises(ConfigError, match=r"^study\.diagnosers: Unknown diagnoser "
                       r"'residual_bnak'; registered: leakage_only, residual_bank\. Did you "
                       r"mean 'residual_bank'\?$"):
        check_diagnosers("study.diagnosers", {"residual_bnak": {}})


def test_a_bad_parameter_or_shape_is_one_line():
    with pytest.raises(ConfigError, match=r"study\.diagnosers\.residual_bank: unknown parameter "
                       r"'windw'.*did you mean 'window'"):
        check_diagnosers("study.diagnosers", {"residual_bank": {"windw": 0.2}})
    with pytest.raises(ConfigError, match=r"study\.diagnosers must be a table of diagnoser "
                       r"names to parameter tables"):
        check_diagnosers("study.diagnosers", ["residual_bank"])
    assert check_diagnosers("s", {"leakage_only": {}}) == {"leakage_only": {}}


def test_the_verdicts_of_a_run_are_scored_against_its_fault(leg):
    out = short_run(leak())
    result = diagnose_run(out.trace, leg, out.config,
                          {"leakage_only": {}, "residual_bank": dict(SHORT_BANK)})
    for name in ("leakage_only", "residual_bank"):
        assert result[name]["diagnosed"] == "internal_leakage knee_cylinder", name
        assert result[name]["correct"] is True and result[name]["false_alarms"] == 0
        assert "internal_leakage" in {a["type"] for a in result[name]["alarms"]}
    bad = diagnose_run(out.trace, leg, out.config, {"residual_bank": {"windw": 0.2}})
    assert set(bad["residual_bank"]) == {"error"}  # a diagnoser that fails leaves the run ok
