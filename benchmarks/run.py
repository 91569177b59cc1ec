"""Timing targets (``make bench``; never part of the tests).

Collects the rows of every benchmark module — each times what a user runs (the whole CLI
command, with its defaults) and the library call, beside a baseline run in the same
process, with the ratio — and prints them in one table with the machine they ran on.
Exit status 1 when a target is missed.

``python benchmarks/run.py [MODULE ...]`` runs only the named modules (``startup``,
``design_space``, ``long_chains``, ``identification``); ``--zarr-designs N`` sets the size
of the Zarr runs (default 10⁸).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

sys.path.insert(0, str(Path(__file__).parent))

from common import Row  # noqa: E402

MODULES = ("startup", "design_space", "long_chains", "identification")


def machine() -> str:
    """The processor, cores and load this table was measured on."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"load {load:.2f} at the start")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("modules", nargs="*", metavar="MODULE",
                        help=f"benchmark modules to run (default: all of {', '.join(MODULES)})")
    parser.add_argument("--zarr-designs", type=float, default=1e8)
    args = parser.parse_args()
    unknown = sorted(set(args.modules) - set(MODULES))
    if unknown:
        parser.error(f"unknown module(s) {', '.join(unknown)}; expected {', '.join(MODULES)}")
    console = Console(width=200)
    console.print(f"machine: {machine()}")
    rows: list[tuple[str, Row]] = []
    for name in args.modules or MODULES:
        start = time.perf_counter()
        module = __import__(name)
        got = (module.rows(int(args.zarr_designs)) if name == "design_space"
               else module.rows())
        rows += [(name, r) for r in got]
        console.print(f"{name}: {len(got)} rows in {time.perf_counter() - start:.0f} s")
    table = Table(title="cellact benchmarks", show_lines=True)
    for col in ("case", "path", "measured", "target", "met", "baseline (same process)",
                "ratio", "note"):
        table.add_column(col, overflow="fold")
    for _, r in rows:
        table.add_row(r.case, r.path, r.value, r.target, "yes" if r.met else "NO",
                      r.baseline, "" if r.ratio is None else f"{r.ratio:.3g}x", r.note)
    console.print(table)
    missed = [r.case for _, r in rows if not r.met]
    console.print("every target met" if not missed else f"missed: {'; '.join(missed)}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
