"""The report's diagnosis sections (hydftc.studies.sweep.verdicts) on a hand-made table."""

import math

import pandas as pd

from hydftc.studies.sweep.verdicts import (
    confusion,
    diagnosers,
    diagnosis_markdown,
    diagnosis_summary,
    harm_counts,
    harm_table,
)

CASES = {  # case -> (fault_type, fault_mode, label)
    "healthy": ("internal_leakage", None, "none"),
    "leak": ("internal_leakage", None, "internal_leakage knee_cylinder"),
    "bias": ("pressure_sensor", "bias", "pressure_sensor knee_cylinder cap (bias)"),
    "stuck": ("position_sensor", "stuck", "position_sensor knee_fe (stuck)"),
}
#: case -> (diagnosed, correct, false alarms, final) of the diagnoser "bank"
VERDICTS = {"healthy": ("none", False, 1, "unknown"),
            "leak": ("internal_leakage knee_cylinder", True, 0, "internal_leakage knee_cylinder"),
            "bias": ("internal_leakage knee_cylinder", False, 0, "unknown"),
            "stuck": ("position_sensor knee_fe (stuck)", True, 0,
                      "position_sensor knee_fe (stuck)")}
#: (case, controller) -> (faulty RMSE joint1, joint2, peak joint1, peak joint2) [deg]
TRACKING = {("leak", "bc2"): (1.0, 2.0, 1.0, 1.0), ("leak", "mine"): (0.4, 0.9, 1.0, 1.05),
            ("bias", "bc2"): (1.0, 1.0, 1.0, 1.0), ("bias", "mine"): (1.0, 1.2, 1.0, 1.0),
            ("stuck", "bc2"): (1.0, 1.0, 2.0, 2.0), ("stuck", "mine"): (1.0, 1.0, 2.0, 2.4),
            ("healthy", "bc2"): (0.1, 0.1, math.nan, math.nan),
            ("healthy", "mine"): (0.1, 0.1, math.nan, math.nan)}


def table() -> pd.DataFrame:
    rows = []
    for (case, ctrl), (r1, r2, p1, p2) in TRACKING.items():
        kind, mode, label = CASES[case]
        diagnosed, correct, alarms, final = VERDICTS[case]
        rows.append({"status": "ok", "controller": ctrl, "faults[0]": case, "fault_type": kind,
                     "fault_mode": mode, "fault_label": label, "faulty_joint1_rmse": r1,
                     "faulty_joint2_rmse": r2, "fault_peak_joint1": p1, "fault_peak_joint2": p2,
                     "diagnosis_bank_diagnosed": diagnosed, "diagnosis_bank_correct": correct,
                     "diagnosis_bank_false_alarms": alarms, "diagnosis_bank_final": final,
                     "diagnosis_bank_error": None})
    return pd.DataFrame(rows)


def test_the_confusion_counts_true_against_diagnosed():
    df = table()
    assert diagnosers(df) == ["bank"]
    rows = {(r.true, r.diagnosed): (r.runs, r.correct) for r in confusion(df, "bank").itertuples()}
    assert rows[("internal_leakage knee_cylinder", "internal_leakage knee_cylinder")] == (2, True)
    assert rows[("pressure_sensor knee_cylinder cap (bias)",
                 "internal_leakage knee_cylinder")] == (2, False)
    # a healthy run with an alarm is diagnosed as its last alarm, and is wrong
    assert rows[("none", "unknown")] == (2, False)
    summary = diagnosis_summary(df, "bank")
    assert summary == {"type and location right": "4/6",
                       "internal leakage for another type": "2",
                       "healthy runs with an alarm": "2/2", "diagnosis failed": "0"}


def test_do_no_harm_and_help_against_bc2():
    harm = harm_table(table(), ["faults[0]"]).set_index("case")
    leak = harm.loc["internal_leakage knee_cylinder"]
    assert math.isclose(leak.rmse_ratio, 0.45) and math.isclose(leak.peak_ratio, 1.05)
    assert leak.no_harm and leak.help == "yes"  # 0.4 and 0.45 of bc2's on the two joints
    bias = harm.loc["pressure_sensor knee_cylinder cap (bias)"]
    assert not bias.no_harm and bias.help == "no"  # RMSE 1.2 x on joint 2
    stuck = harm.loc["position_sensor knee_fe (stuck)"]
    assert not stuck.no_harm and stuck.help == "-"  # peak 1.2 x; no help expected
    assert "none" not in harm.index  # healthy runs are not cases
    counts = harm_counts(harm_table(table(), ["faults[0]"]))
    assert counts.loc["mine"].to_dict() == {"do no harm": "1/3", "help": "1/2"}


def test_the_markdown_has_both_sections():
    text = diagnosis_markdown(table(), ["faults[0]"], lambda f: f.to_string())
    assert "## Diagnosis: the true fault against what each diagnoser named" in text
    assert "### Confusion, `bank`" in text and "## Do no harm and help, against bc2" in text
    no_bc2 = table()[lambda d: d.controller != "bc2"]
    assert "Do no harm" not in diagnosis_markdown(no_bc2, ["faults[0]"], str)
