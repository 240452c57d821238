"""``python -m hydftc.cli``: the ``hydftc`` command."""

from hydftc.cli import entry_point

entry_point()
