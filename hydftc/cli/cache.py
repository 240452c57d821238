"""The ``hydftc cache`` command: show or clear the generated-kernel cache.

``hydftc cache [--clear]`` (`hydftc.compiler.cfuncs`).
"""

from __future__ import annotations

import argparse
from typing import Any

from hydftc.cli.exits import EXIT_OK


def _cmd_cache(args: argparse.Namespace) -> int:
    from hydftc.compiler.cfuncs import cached_kernel_files, clear_kernel_cache, kernel_directory

    if args.clear:
        print(f"removed {clear_kernel_cache()} files from {kernel_directory()}")
        return EXIT_OK
    files = cached_kernel_files()
    sources = [f for f in files if f.suffix == ".py"]
    size = sum(f.stat().st_size for f in files) / 1e6
    print(f"{kernel_directory()}: {len(sources)} generated kernels, "
          f"{len(files)} files, {size:.1f} MB")
    return EXIT_OK


def add_cache_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``cache [--clear]``.

    Args:
        subparsers: The ``add_subparsers()`` object of the ``hydftc`` parser.

    Returns:
        The ``cache`` sub-parser (its handler is in ``handler``).
    """
    parser = subparsers.add_parser("cache", help="show or clear the generated-kernel cache",
                                   description="Show where the per-robot generated kernels are "
                                   "cached (the kernels folder of $HYDFTC_CACHE_DIR, else of "
                                   "$XDG_CACHE_HOME/hydftc, else of ~/.cache/hydftc) and how "
                                   "many there are, or delete them (a later run regenerates "
                                   "what it needs).")
    parser.add_argument("--clear", action="store_true", help="delete the cached kernels")
    parser.set_defaults(handler=_cmd_cache)
    return parser
