"""Timing targets of the dynamics (run by ``make bench``, never by the tests).

Prints one table: case, N, cellact's time, the target, the dense baseline where it fits
in memory, and whether the target is met. Times are the best of a few repeats.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from collections.abc import Callable

import numpy as np
import scipy.linalg as sl
from rich.console import Console
from rich.table import Table

from cellact import designs
from cellact.analysis.frequency import frequency_response, log_grid
from cellact.analysis.modes import natural_modes
from cellact.analysis.signals import EXPERIMENT_CHIRP, chirp
from cellact.analysis.simulate import simulate
from cellact.dynamics.formulations import chain_model, linearize


def best(fn: Callable[[], object], repeats: int = 3) -> tuple[float, object]:
    """Best wall time of ``repeats`` calls, and the last result."""
    times, result = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return min(times), result


def chain(n: int, damping: str = "none"):  # noqa: ANN201
    return designs.load("paper_prototype", [f"chain.units={n}", f"damping.model={damping}"])


def main() -> int:
    rows: list[tuple[str, ...]] = []
    ok = True

    def row(case: str, n: int, seconds: float, target: float, baseline: str, note: str = "")\
            -> None:
        nonlocal ok
        passed = seconds < target
        ok &= passed
        rows.append((case, f"{n:,}", f"{seconds * 1e3:.3g} ms", f"< {target * 1e3:.4g} ms",
                     baseline, "yes" if passed else "NO", note))

    # 1. all 2N modes of N = 1,000 against scipy.linalg.eigh on the dense assembled matrices
    n = 1000
    model = linearize(chain(n))
    t_ours, (w2, _) = best(lambda: natural_modes(model), 2)
    nonlinear = chain_model(chain(n))
    q = np.zeros(2 * n)
    m_q = nonlinear.mass_matrix(q)
    k_q = nonlinear.stiffness(q).toarray()
    t_dense, w2_dense = best(lambda: sl.eigh(k_q, m_q), 2)
    err = float(np.max(np.abs(w2 - w2_dense[0]) / w2_dense[0]))
    row("all 2N modes", n, t_ours, t_dense, f"eigh dense {t_dense * 1e3:.4g} ms",
        f"max rel. diff {err:.1e}")
    ok &= err < 1e-8

    # the general solver (for chains that are not uniform, e.g. with a load)
    general = dataclasses.replace(model, cell=None)
    t_gen, (w2_gen, _) = best(lambda: natural_modes(general), 2)
    err = float(np.max(np.abs(w2_gen - w2_dense[0]) / w2_dense[0]))
    rows.append(("all 2N modes, general path (dense eigh)", f"{n:,}", f"{t_gen * 1e3:.4g} ms", "",
                 f"eigh dense {t_dense * 1e3:.4g} ms", "", f"max rel. diff {err:.1e}"))

    # 2. lowest 20 modes of N = 10,000; the dense baseline is extrapolated (N^3, 8 N^2 B)
    n = 10_000
    model = linearize(chain(n))
    est = t_dense * (n / 1000) ** 3
    dense_note = f"dense not run: ~{est:.0f} s, {8 * (2 * n) ** 2 / 1e9:.1f} GB a matrix"
    t_low, (w_low, _) = best(lambda: natural_modes(model, lowest=20), 3)
    row("lowest 20 modes", n, t_low, 2.0, dense_note,
        f"f1 = {math.sqrt(w_low[0]) / 2 / math.pi:.4g} Hz")
    general = dataclasses.replace(model, cell=None)
    t_lanczos, (w_lan, _) = best(lambda: natural_modes(general, lowest=20), 3)
    err = float(np.max(np.abs(w_lan - w_low) / w_low))
    row("lowest 20 modes, shift-invert Lanczos", n, t_lanczos, 2.0, dense_note,
        f"max rel. diff to closed form {err:.1e}")

    # 3. 10,000 frequency points for N = 1
    model = linearize(designs.paper_prototype())
    grid = log_grid(0.3, 500.0, 10_000)
    t_fr, _ = best(lambda: frequency_response(model, grid, markers=False), 5)
    row("frequency response, 10,000 points", 1, t_fr, 0.010, "")

    # 4. 1 s of the experiment's chirp through the nonlinear model
    signal = chirp(1.0, EXPERIMENT_CHIRP["f_start"], EXPERIMENT_CHIRP["f_end"],
                   EXPERIMENT_CHIRP["v_min"], EXPERIMENT_CHIRP["v_max"])
    for n, target in ((1, 1.0), (100, 30.0)):
        design = chain(n, "modal")
        t_sim, _ = best(lambda d=design: simulate(d, signal, 1.0, 5000, linear=False),
                        2 if n == 1 else 1)
        row("1 s chirp, nonlinear", n, t_sim, target, "")

    # 5. cost of one right-hand side evaluation against N
    per_unit = []
    for n in (1, 10, 100, 1000, 10_000, 100_000):
        m = chain_model(chain(n))
        z = np.zeros(2 * n)
        zd = np.full(2 * n, 1e-3)
        reps = max(20, 20000 // n)
        t, _ = best(lambda m=m, z=z, zd=zd, reps=reps: [m.accelerations(z, zd, 0.1)
                                                        for _ in range(reps)], 3)
        per_call = t / reps
        per_unit.append((n, per_call))
        rows.append(("one RHS evaluation", f"{n:,}", f"{per_call * 1e6:.4g} µs", "linear in N",
                     "", "", f"{per_call / n * 1e9:.4g} ns per unit"))
    big = [c / n for n, c in per_unit if n >= 1000]
    linear_growth = max(big) / min(big) < 3
    ok &= linear_growth

    table = Table(title="cellact benchmarks (this machine)")
    for col in ("case", "N", "cellact", "target", "dense baseline", "met", "note"):
        table.add_column(col)
    for r in rows:
        table.add_row(*r)
    console = Console(width=160)
    console.print(table)
    console.print(f"RHS cost per unit from N = 1,000 to 100,000 varies by "
                  f"{max(big) / min(big):.2f}x: {'linear' if linear_growth else 'NOT linear'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
