"""The version of hydftc (kept in one module that imports nothing, so any module may read it)."""

__version__ = "0.2.0"
