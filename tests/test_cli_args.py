"""The argument validators shared by the commands (hydftc.cli.args)."""

import argparse

import pytest
from command_line import CONFIG

from hydftc.cli import args
from hydftc.cli.app import build_parser
from hydftc.core.errors import ConfigError, RegistryError


def test_parse_override():
    assert args.parse_override("simulation.duration=2") == ("simulation.duration", 2)
    assert args.parse_override("metrics.healthy_window=[0.5, 1.0]")[1] == [0.5, 1.0]
    assert args.parse_override("x.y=force_rate") == ("x.y", "force_rate")
    assert args.parse_override('x.y="a b"') == ("x.y", "a b")
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        args.parse_override("a..b=1")
    with pytest.raises(args.UsageError, match="not valid TOML"):
        args.parse_override("a.b=[1,")


def test_later_overrides_win():
    assert args.parse_overrides(["a.b=1", "a.b=2"]) == {"a.b": 2}
    assert args.parse_overrides(None) == {}


def test_parse_controllers():
    assert args.parse_controllers(" proposed, bc2,proposed ") == ["proposed", "bc2"]
    with pytest.raises(args.UsageError, match="names no controller"):
        args.parse_controllers(" , ")
    with pytest.raises(RegistryError, match="Did you mean 'bc2'"):
        args.parse_controllers("proposed,bc3")
    assert args.parse_names("mine,bc2") == ["mine", "bc2"]  # names of runs: not checked


def test_parse_formats():
    assert args.parse_formats("PNG, pdf,png") == ("png", "pdf")
    with pytest.raises(args.UsageError, match="allowed formats are png, pdf, svg"):
        args.parse_formats("png,gif")
    with pytest.raises(args.UsageError, match="allowed formats"):
        args.parse_formats(",")


@pytest.mark.parametrize("text", ["0", "-1", "two", "1.5"])
def test_positive_int_refuses(text):
    with pytest.raises(argparse.ArgumentTypeError, match="must be a positive integer"):
        args.positive_int(text)


def test_positive_numbers():
    assert args.positive_int("3") == 3
    assert args.positive_float("0.5") == 0.5
    with pytest.raises(argparse.ArgumentTypeError, match="must be a positive number"):
        args.positive_float("nan")


def test_stream_outputs_are_accepted():
    args.check_outputs(files=["/dev/null", "/dev/stdout"])


def test_quiet_option_silences_progress():
    parsed = build_parser().parse_args(["compare", CONFIG, "--quiet"])
    assert args.progress_shown(parsed) is False
    assert args.progress_shown(build_parser().parse_args(["compare", CONFIG])) is None
