"""Start-up of the command line: ``cellact --help`` and ``cellact validate`` (issue 8, part 5).

Each command is timed whole, in a new process, best of 5, beside two baselines timed the
same way in the same run: the interpreter alone (``python -c pass``) and ``python -c
"import numpy"`` (the floor of any command that computes). The ratio is the numpy
baseline's time over ours (> 1 would be faster than importing numpy); the note gives ours
as a multiple of the bare interpreter. ``validate`` reads the default design with its
units; the first run fills pint's disk cache, and the best of 5 is a run that reads it.
"""

from __future__ import annotations

import subprocess
import sys
import time

from common import Row, run_cli

__all__ = ["rows"]

REPEATS = 5
TARGET_S = 0.6


def _python(code: str, repeats: int = REPEATS) -> float:
    """Best wall time (s) of ``python -c CODE`` in a new process, as ``run_cli`` times."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
        times.append(time.perf_counter() - t)
    return min(times)


def rows() -> list[Row]:
    """One row per command: its best time, the target, the numpy baseline and the ratio."""
    interpreter = _python("pass")
    numpy = _python("import numpy")
    out = []
    for args in (["--help"], ["validate"]):
        ours = run_cli(args, repeats=REPEATS)
        out.append(Row(
            case=f"cellact {' '.join(args)}, whole command",
            path="CLI",
            value=f"{ours:.3f} s",
            target=f"< {TARGET_S} s",
            met=ours < TARGET_S,
            baseline=f'python -c "import numpy" {numpy:.3f} s',
            ratio=numpy / ours,
            note=f"best of {REPEATS}; {ours / interpreter:.1f}x python -c pass "
                 f"({interpreter:.3f} s)",
        ))
    return out


if __name__ == "__main__":
    for row in rows():
        print(f"{row.case}: {row.value} (target {row.target}, {'met' if row.met else 'MISSED'}); "
              f"baseline {row.baseline}, ratio {row.ratio:.2f}; {row.note}")
