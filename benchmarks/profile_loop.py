"""Where the compiled loop spends its time: `python benchmarks/profile_loop.py [CONFIG]`.

A script for developers (Linux `perf` needed). It compiles the loop afresh into temporary numba
and hydftc caches, so that the machine code's symbols are known in this process, writes them
to ``/tmp/perf-<pid>.map`` (perf's format for JIT code: start, size, name per line), then runs
the warm loop `--repeats` times under ``perf record`` attached to this process only, and prints
the functions by their share of the samples (``perf report --sort sym``). The cold compile takes
about a minute.
"""

from __future__ import annotations

import argparse
import gc
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", default=str(REPO / "configs" / "paper_tables.toml"))
    parser.add_argument("--controller", default="proposed")
    parser.add_argument("--repeats", type=int, default=3, help="warm runs profiled")
    parser.add_argument("--top", type=int, default=30, help="functions printed")
    return parser.parse_args()


def write_symbol_map() -> int:
    """Write the JIT code's symbols of every numba library in this process; returns their count."""
    from numba.core.codegen import CodeLibrary

    symbols = set()
    for library in (o for o in gc.get_objects() if isinstance(o, CodeLibrary)):
        try:
            functions = [f.name for f in library._final_module.functions if not f.is_declaration]
        except Exception:  # a library loaded from a cache has no IR: not ours to map
            continue
        for name in functions:
            address = library._codegen._engine.get_function_address(name)
            if address:
                symbols.add((address, name))
    ordered = sorted(symbols)
    ends = [a for a, _ in ordered[1:]] + [ordered[-1][0] + 4096] if ordered else []
    with open(f"/tmp/perf-{os.getpid()}.map", "w") as out:
        for (address, name), end in zip(ordered, ends, strict=True):
            out.write(f"{address:x} {end - address:x} {name}\n")
    return len(ordered)


def main() -> None:
    """Compile, map, profile and print (see the module's docstring)."""
    args = _arguments()
    with tempfile.TemporaryDirectory(prefix="hydftc_profile_") as caches:
        os.environ["NUMBA_CACHE_DIR"] = str(Path(caches) / "numba")
        os.environ["HYDFTC_CACHE_DIR"] = str(Path(caches) / "hydftc")
        from hydftc import build_scenario, load_config
        from hydftc.simulation.runner import prepare

        scenario = build_scenario(load_config(args.config))
        prepare(scenario, args.controller)  # compiles
        print(f"{write_symbol_map()} compiled functions mapped", file=sys.stderr)
        data = Path(caches) / "perf.data"
        perf = subprocess.Popen(["perf", "record", "-F", "2999", "-p", str(os.getpid()), "-o",
                                 str(data)], stderr=subprocess.DEVNULL)
        time.sleep(1.0)  # perf attaches
        for _ in range(args.repeats):
            run = prepare(scenario, args.controller)
            run.loop(*run.arguments)
        perf.send_signal(signal.SIGINT)
        perf.wait()
        report = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--sort",
                                 "sym", "--stdio"], capture_output=True, text=True).stdout
    lines = [line for line in report.splitlines() if "%" in line and not line.startswith("#")]
    for line in lines[: args.top]:
        print(re.sub(r"(B\d+v\d+)\S*", r"\1", line))  # numba's mangled argument types cut


if __name__ == "__main__":
    main()
