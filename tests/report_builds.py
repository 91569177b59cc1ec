"""The report of every built-in design, built once per test run and shared by the report
tests and the browser test (a helper module, not a test file).

The four reports are built by the command line, as a user runs it, in parallel
subprocesses: the flapping-wing report alone takes most of the time.
"""

from __future__ import annotations

import atexit
import shutil
import subprocess
import sys
import tempfile
import time
from functools import cache
from pathlib import Path

from cellact import designs


def cellact(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """``cellact ARGS`` in ``cwd``, as a user runs it."""
    return subprocess.run([sys.executable, "-m", "cellact", *args], cwd=cwd, text=True,
                          capture_output=True, timeout=600)


@cache
def reports() -> dict[str, Path]:
    """``{design name: report folder}`` for every built-in design; the folders live until
    the test run ends."""
    root = Path(tempfile.mkdtemp(prefix="cellact-reports-"))
    atexit.register(shutil.rmtree, root, ignore_errors=True)
    start = time.perf_counter()
    runs = {name: subprocess.Popen([sys.executable, "-m", "cellact", "report", name, "-o",
                                    name], cwd=root, text=True, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE)
            for name in designs.names()}
    for name, run in runs.items():
        out, err = run.communicate(timeout=900)
        assert run.returncode == 0, f"cellact report {name}: {err}"
        assert "report written to" in out
    reports.seconds = time.perf_counter() - start  # type: ignore[attr-defined]
    return {name: root / name for name in runs}
