"""Fitting a measured record from a start 10x off (issue 10): a 24 s record at 2.5 kHz,
two parameters (k_x, k_y), target under 10 s for the whole command.

The record is the one of tests/test_time_domain_fit.py (a linear chirp within the linear
range, 0.2 % sensor noise) of a design whose k_x is 10x the shipped file's, written as a CSV
with units, and fitted from paper_prototype.toml's values with the defaults a user gets
(Welch estimate, 8 hypercube starts, 200 bootstrap resamples). Beside it, in this process:
the library call on the estimated FRF, and a baseline, the same library fit started at the
truth with no multistart and no bootstrap (the floor of any fit of these data).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from common import Row, best, run_cli

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

__all__ = ["rows"]

TARGET_S = 10.0
SETS = ["damping.ratio=0.02"]


def rows() -> list[Row]:
    """The CLI and library timings of the fit."""
    import numpy as np

    from cellact import designs
    from cellact.analysis.fit import fit_model
    from cellact.measure.frf import estimate_frf
    from test_time_domain_fit import chirp_record

    truth = designs.load("paper_prototype", [*SETS, "layer2.k_x=120 N/mm"])
    record = chirp_record(truth)
    with tempfile.TemporaryDirectory() as folder:
        data = Path(folder) / "record.csv"
        lines = ["time [s],voltage [V],displacement [um]"]
        lines += [f"{t:.7f},{v:.7f},{y * 1e6:.6f}"
                  for t, v, y in zip(record.time, record.input, record.output, strict=True)]
        data.write_text("\n".join(lines) + "\n")
        cli = run_cli(["fit", "paper_prototype", str(data), "--fit", "k_x,k_y",
                       *(a for s in SETS for a in ("--set", s))])
    start = designs.load("paper_prototype", SETS)
    frf = estimate_frf(record, fmin=1.0)
    library, result = best(lambda: fit_model(start, frf, ["k_x", "k_y"]), repeats=1)
    floor, _ = best(lambda: fit_model(truth, frf, ["k_x", "k_y"], multistart=0, bootstrap=0),
                    repeats=1)
    error = max(abs(result.values[0] / 120e3 - 1), abs(result.values[1] / 4.3e3 - 1))
    note = (f"{len(record.time)} samples; {frf.averages} Welch averages; fitted within "
            f"{100 * error:.3f} % of the truth, from {result.start}, {result.evaluations} "
            f"model evaluations")
    return [
        Row(case="fit a 24 s record at 2.5 kHz, 2 parameters, start 10x off", path="CLI",
            value=f"{cli:.2f} s", target=f"< {TARGET_S:g} s", met=cli < TARGET_S,
            baseline=f"fit started at the truth {floor:.2f} s", ratio=floor / cli, note=note),
        Row(case="the same fit, library call on the FRF", path="library",
            value=f"{library:.2f} s", target=f"< {TARGET_S:g} s", met=library < TARGET_S,
            baseline=f"fit started at the truth {floor:.2f} s", ratio=floor / library,
            note=f"fit_model defaults; bootstrap {result.bootstrap_samples} resamples"),
    ] if np.isfinite(error) else []


if __name__ == "__main__":
    for row in rows():
        print(row)
