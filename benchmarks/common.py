"""What every benchmark shares: a timer, the row it reports, and the CLI runner.

Each benchmark module has ``rows() -> list[Row]``; ``benchmarks/run.py`` prints them all
in one table. Every row times what a user runs (the CLI, with its defaults) or the
library call, beside a baseline run in the same process, and gives the ratio of the two.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Row", "best", "run_cli", "CELLACT"]

#: The installed command, next to this interpreter (``.venv/bin/cellact``).
CELLACT = str(Path(sys.executable).with_name("cellact"))


@dataclass(frozen=True)
class Row:
    """One line of the benchmark table.

    ``path`` is ``"API"`` or ``"CLI"``; ``value`` is what was measured, written with its
    unit (``"1.2 s"``, ``"3.4e7 designs/s"``); ``baseline`` names the baseline and its
    figure; ``ratio`` is ours over the baseline in the sense that > 1 is better, or None;
    ``met`` is whether the target holds.
    """

    case: str
    path: str
    value: str
    target: str
    met: bool
    baseline: str = ""
    ratio: float | None = None
    note: str = ""


def best(fn: Callable[[], object], repeats: int = 3) -> tuple[float, object]:
    """Best wall time of ``repeats`` calls (s), and the last result."""
    times, result = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return min(times), result


def run_cli(args: Sequence[str], cwd: str | Path | None = None, repeats: int = 1,
            timeout: float = 1800.0) -> float:
    """Best wall time (s) of the whole ``cellact ARGS`` command in a new process.

    Raises ``RuntimeError`` with the command's stderr when it fails.
    """
    env = {**os.environ, "COLUMNS": "160"}
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        done = subprocess.run([CELLACT, *args], cwd=cwd, capture_output=True, text=True,
                              timeout=timeout, env=env)
        times.append(time.perf_counter() - t)
        if done.returncode != 0:
            raise RuntimeError(f"cellact {' '.join(args)} failed ({done.returncode}): "
                               f"{done.stderr.strip()[-500:]}")
    return min(times)
