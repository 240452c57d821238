"""Argument validators and options shared by the commands of ``hydftc``.

``--set KEY=VALUE`` parses VALUE as TOML (``--set simulation.duration=2.0``,
``--set 'metrics.healthy_window=[0.5, 1.0]'``); a bare word that is not TOML is taken as a
string (``--set disturbances.matched.interpretation=force_rate``).
"""

from __future__ import annotations

import argparse
import re
import tomllib
from collections.abc import Callable, Sequence
from typing import Any

from hydftc.controllers.registry import registry
from hydftc.core.atomic import check_writable
from hydftc.core.errors import ConfigError
from hydftc.simulation.runner import BACKEND_CHOICES

#: Figure file formats of ``plot`` / ``figures`` (matplotlib savefig formats).
PLOT_FORMATS = ("png", "pdf", "svg")
#: The ``--jobs`` help of the commands that run a comparison.
JOBS_HELP = "worker processes (default: one per controller; 1 on a single core)"
# A --set value that is not TOML but matches this is taken as a bare string.
_BARE_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*")


class UsageError(ConfigError):
    """Invalid command-line input (exit code 2)."""


# --------------------------------------------------------------------------- overrides
def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` -> (KEY, VALUE parsed as TOML).

    Raises:
        UsageError: If there is no "=", the key is empty or VALUE is not valid TOML.
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or not all(part for part in key.split(".")):
        raise UsageError(f"--set {text!r} must look like KEY=VALUE, e.g. simulation.duration=2.0")
    try:
        return key, tomllib.loads(f"value = {raw.strip()}")["value"]
    except (tomllib.TOMLDecodeError, RecursionError) as err:
        if _BARE_WORD.fullmatch(raw.strip()):
            return key, raw.strip()
        raise UsageError(f"--set {text!r}: VALUE is not valid TOML ({err})") from None


def parse_overrides(items: Sequence[str] | None) -> dict[str, Any]:
    """All ``--set`` items as a dotted-key override mapping (later items win)."""
    return dict(parse_override(item) for item in items or ())


# --------------------------------------------------------------------------- lists
def parse_names(text: str) -> list[str]:
    """"proposed,bc2" -> ["proposed", "bc2"] (names of runs to show; not checked here).

    Raises:
        UsageError: If the list is empty.
    """
    names = list(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    if not names:
        raise UsageError(f"--controllers {text!r} names no controller")
    return names


def parse_controllers(text: str) -> list[str]:
    """"proposed,bc2" -> ["proposed", "bc2"], checked against the registry.

    Raises:
        UsageError: If the list is empty.
        RegistryError: On an unknown name (the message lists the registered ones).
    """
    names = parse_names(text)
    for name in names:
        registry.factory(name)
    return names


def parse_formats(text: str) -> tuple[str, ...]:
    """"png,pdf" -> ("png", "pdf").

    Raises:
        UsageError: If a format is not one of `PLOT_FORMATS` or none is given.
    """
    formats = tuple(dict.fromkeys(f.strip().lower() for f in text.split(",") if f.strip()))
    bad = [f for f in formats if f not in PLOT_FORMATS]
    if bad or not formats:
        raise UsageError(f"--formats {text!r}: allowed formats are {', '.join(PLOT_FORMATS)}")
    return formats


# --------------------------------------------------------------------------- numbers
def bounded(cast: Callable[[str], Any], accept: Callable[[Any], bool],
            allowed: str) -> Callable[[str], Any]:
    """An argparse type: `cast` the text and require `accept(value)`, else name what is allowed.

    Args:
        cast: ``int`` or ``float``.
        accept: Whether a cast value is allowed.
        allowed: What is allowed, for the message (e.g. "an integer >= 1").
    """

    def parse(text: str) -> Any:
        try:
            value = cast(text)
        except ValueError:
            value = None
        if value is None or not accept(value):
            raise argparse.ArgumentTypeError(f"{text!r} must be {allowed}")
        return value

    return parse


def positive(cast: Callable[[str], Any], what: str) -> Callable[[str], Any]:
    """An argparse type: `cast` the text and require a value > 0 (`what`: "number", ...)."""
    return bounded(cast, lambda value: value > 0, f"a positive {what}")


positive_float = positive(float, "number")
positive_int = positive(int, "integer")


# --------------------------------------------------------------------------- outputs
def check_outputs(directories: Sequence[str | None] = (), files: Sequence[str | None] = ()) -> None:
    """Fail before any simulation if an output could not be written (`check_writable`)."""
    for directory in directories:
        if directory:
            check_writable(directory, directory=True)
    for path in files:
        if path:
            check_writable(path)


def progress_shown(args: argparse.Namespace) -> bool | None:
    """Progress of a command: never with ``--quiet``, else only on a terminal (None)."""
    return False if getattr(args, "quiet", False) else None


# --------------------------------------------------------------------------- shared options
def add_quiet(parser: argparse.ArgumentParser) -> None:
    """``--quiet``: no progress bar or compile notice."""
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar or compile notice (they are shown only on a "
                        "terminal anyway)")


def add_backend(parser: argparse.ArgumentParser) -> None:
    """``--backend compiled|python``."""
    parser.add_argument("--backend", choices=BACKEND_CHOICES, default="compiled",
                        help="closed-loop implementation (default: compiled)")


def add_set(parser: argparse.ArgumentParser) -> None:
    """``--set KEY=VALUE`` (repeatable; parsed by `parse_overrides`)."""
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                        help="override a config value; VALUE is TOML (repeatable)")


def add_scenario_arguments(parser: argparse.ArgumentParser, json_help: str) -> None:
    """CONFIG, ``--backend``, ``--json PATH``, ``--set`` and ``--quiet`` of run-like commands."""
    parser.add_argument("config", metavar="CONFIG", help="scenario TOML file")
    add_backend(parser)
    parser.add_argument("--json", metavar="PATH", help=json_help)
    add_set(parser)
    add_quiet(parser)
