"""Pinocchio's URDF parser (urdfdom) behind one call that speaks in one line.

urdfdom reports why it rejects a file on the process's C-level stderr (file descriptor 2), two
lines per reason, the second naming its own C++ source file (``at line 607 in
/project/urdfdom/urdf_parser/src/joint.cpp``), while Pinocchio raises only "does not contain a
valid URDF model". :func:`build_model` redirects descriptor 2 to a temporary file for the
duration of the parse, and turns what urdfdom wrote into the reason of one ``ModelError`` line.

urdfdom also drops parts it cannot parse and goes on (an ``<inertial>`` with a non-numeric mass
made the link massless): any ``Error:`` line on a successful parse is an error here too. Lines
of another level (``Warning:``, ``Info:``) are passed on as one-line Python warnings.

Redirecting descriptor 2 is process-wide: output another thread writes to it during the parse
(milliseconds) lands in the capture and is dropped.
"""

from __future__ import annotations

import os
import re
import sys
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple, TypeVar

import pinocchio as pin

from hydftc.core.errors import ModelError

T = TypeVar("T")

# "Error:   Joint [hip_fe] is of type REVOLUTE ..." (console_bridge's level prefix)
_LEVEL = re.compile(r"^(?P<level>Error|Warning|Info|Debug):\s*(?P<text>.*)$")
# "         at line 607 in /project/urdfdom/urdf_parser/src/joint.cpp"
_LOCATION = re.compile(r"^at line \d+ in \S+$")


class Message(NamedTuple):
    """One message of urdfdom, without its source location."""

    level: str  # "Error", "Warning", "Info", "Debug" (or "" for an unprefixed line)
    text: str


def capture_stderr(call: Callable[[], T]) -> tuple[T | None, BaseException | None, str]:
    """Run `call` with file descriptor 2 redirected to a temporary file.

    Returns:
        (result, exception, text): the result (None if it raised), the exception it raised
        (None if none) and what was written to descriptor 2 meanwhile. Without a usable
        descriptor 2 (closed), `call` runs uncaptured and text is "".
    """
    if sys.stderr is not None:  # None under pythonw
        sys.stderr.flush()  # Python's buffered text goes out before the redirect
    try:
        saved = os.dup(2)
    except OSError:
        try:
            return call(), None, ""
        except Exception as exc:  # noqa: BLE001 - handed back to the caller
            return None, exc, ""
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        result: T | None = None
        error: BaseException | None = None
        try:
            result = call()
        except Exception as exc:  # noqa: BLE001 - handed back to the caller
            error = exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        sink.seek(0)
        text = sink.read().decode("utf-8", errors="replace")
    return result, error, text


def parse_messages(text: str) -> list[Message]:
    """The messages of urdfdom in `text`, without the lines naming its C++ source."""
    messages = []
    for line in text.splitlines():
        line = line.strip()
        if not line or _LOCATION.fullmatch(line):
            continue
        match = _LEVEL.fullmatch(line)
        messages.append(Message(match["level"], match["text"]) if match else Message("", line))
    return messages


def _first_sentence(text: str) -> str:
    """Up to the first ". " (urdfdom appends advice after its reason)."""
    head, sep, _ = text.partition(". ")
    return head + "." if sep else text


def _reason(messages: list[Message]) -> str:
    return "; ".join(_first_sentence(m.text) for m in messages)


def build_model(path: Path) -> pin.Model:
    """Build the Pinocchio model of a URDF; urdfdom's reasons go into the error.

    Args:
        path: The URDF file.

    Returns:
        The model.

    Raises:
        ModelError: urdfdom rejected the file, or reported an error while parsing it (it
            then drops the offending part); one line with urdfdom's reasons.
    """
    model, error, text = capture_stderr(lambda: pin.buildModelFromUrdf(str(path)))
    messages = parse_messages(text)
    if error is not None or model is None:
        reasons = [m for m in messages if m.level in ("Error", "")]
        reason = _reason(reasons) if reasons else _exception_line(error)
        raise ModelError(f"{path.name}: urdfdom could not build the model: {reason}") from error
    errors = [m for m in messages if m.level == "Error"]
    if errors:
        raise ModelError(f"{path.name}: urdfdom reported an error (it drops the part it cannot "
                         f"parse): {_reason(errors)}")
    for message in messages:
        warnings.warn(f"{path.name}: urdfdom: {message.text}", stacklevel=3)
    return model


def _exception_line(error: BaseException | None) -> str:
    """The first line of an exception's message, or its type name."""
    lines = str(error).strip().splitlines() if error is not None else []
    return lines[0] if lines else type(error).__name__
