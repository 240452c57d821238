"""``python -m hydftc.cli``: the ``hydftc`` console script."""

from hydftc.cli.app import entry_point

if __name__ == "__main__":
    entry_point()
