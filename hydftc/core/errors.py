"""Exceptions of hydftc: one root, each subclass also a matching built-in."""

from __future__ import annotations


class HydftcError(Exception):
    """Root of every error hydftc raises on purpose."""


class ModelError(HydftcError, ValueError):
    """A robot description (URDF or its hydraulic annotation) is invalid."""


class ConfigError(HydftcError, ValueError):
    """A scenario or study configuration is invalid."""


class RegistryError(HydftcError, KeyError):
    """A name is not registered (controller, profile, ...)."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class SimulationError(HydftcError, RuntimeError):
    """A simulation stopped because its state became non-physical."""


class RecordError(HydftcError, ValueError):
    """A run record file is missing, damaged, truncated or not a hydftc record."""


class OutputError(HydftcError, ValueError):
    """An output path cannot be written (not a regular file or a stream, not writable)."""


class CompiledCodeError(HydftcError, TypeError):
    """An object holding process-local compiled code (kernel addresses) was pickled or changed."""
