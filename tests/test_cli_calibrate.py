"""The ``hydftc calibrate`` command (hydftc.cli.calibrate): its argument validators."""

import argparse

import pytest
from command_line import CONFIG, run_main

from hydftc.cli import calibrate


def test_counts_and_margins():
    assert calibrate._count("3") == 3
    assert calibrate._margin("1.5") == 1.5
    for text in ("0", "x", "1.5"):
        with pytest.raises(argparse.ArgumentTypeError, match="must be an integer >= 1"):
            calibrate._count(text)
    for text in ("1", "inf", "nan", "x"):
        with pytest.raises(argparse.ArgumentTypeError, match="must be a number > 1"):
            calibrate._margin(text)


def test_bad_seed_is_one_line():
    code, _, err = run_main(["calibrate", CONFIG, "--seed", "one"])
    assert code == 2
    assert err.strip().splitlines() == [
        "hydftc: error: calibrate: argument --seed: invalid int value: 'one'"]
