"""Long chains end to end (issue 8, part 4): modes, bode and simulate of N units.

Each case is timed as the whole CLI command in a new process (:func:`run_cli`) and as the
library call, beside a baseline run in this process; the ratio is baseline over ours
(> 1 is better). The defaults a user gets are kept: modal damping of 1 %, statics
included. ``python benchmarks/long_chains.py`` prints the rows.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sl
from common import Row, best, run_cli

from cellact import designs
from cellact.analysis.frequency import frequency_response, log_grid
from cellact.analysis.modes import analyze_modes
from cellact.analysis.signals import EXPERIMENT_CHIRP, chirp
from cellact.analysis.simulate import simulate
from cellact.dynamics.formulations import linearize

__all__ = ["rows"]

BIG = 10_000


def _design(n: int, *sets: str):  # noqa: ANN202
    return designs.load("paper_prototype", [f"chain.units={n}", *sets])


def _dense_modes_extrapolated(n_small: int, n_big: int) -> tuple[float, float]:
    """(measured s at n_small, extrapolated s at n_big) of the dense route the old default
    took: ``eigh`` of the dense junction matrices, O(N³)."""
    model = linearize(_design(n_small, "damping.model=none"))
    k, m = model.stiffness.toarray(), model.mass.toarray()
    t, _ = best(lambda: sl.eigh(k, m), 1)
    return t, t * (n_big / n_small) ** 3


def _modes_rows() -> list[Row]:
    n_small = 500
    t_small, baseline = _dense_modes_extrapolated(n_small, BIG)
    base = (f"dense eigh at N = {n_small} ({t_small:.2g} s) x (N/{n_small})³ = "
            f"{baseline:.3g} s")
    t_cli = run_cli(["modes", "--lowest", "20", "--set", f"chain.units={BIG}"], repeats=3)
    t_api, result = best(lambda: analyze_modes(linearize(_design(BIG)), lowest=20), 3)
    f1 = float(result.natural_frequencies_hz[0])
    return [
        Row(f"modes --lowest 20, N = {BIG:,}", "CLI", f"{t_cli:.3g} s", "< 3 s", t_cli < 3,
            base, baseline / t_cli, f"f1 = {f1:.4g} Hz"),
        Row(f"modes --lowest 20, N = {BIG:,}", "API", f"{t_api:.3g} s", "< 3 s", t_api < 3,
            base, baseline / t_api, "linearize + analyze_modes (zeros, masses)"),
    ]


def _old_bode(model, grid) -> np.ndarray:  # noqa: ANN001
    """The engine bode used before: one sparse LU (splu) per frequency."""
    import scipy.sparse as sps
    import scipy.sparse.linalg as spl

    m, k, c = (x.tocsc().astype(complex) for x in (model.mass, model.stiffness,
                                                   model.sparse_damping))
    b, row = model.input_vector("voltage").astype(complex), model.output_vector("output")
    return np.array([row @ spl.splu(sps.csc_matrix(k - w**2 * m + 1j * w * c)).solve(b)
                     for w in 2 * math.pi * grid])


def _bode_rows() -> list[Row]:
    grid = log_grid(0.3, 500.0, 1000)
    undamped = linearize(_design(BIG, "damping.model=none"))
    t_base, _ = best(lambda: _old_bode(undamped, grid), 1)
    base = f"old engine, splu per frequency (undamped: its dense modal C cannot be formed) " \
           f"{t_base:.3g} s"
    t_cli = run_cli(["bode", "--set", f"chain.units={BIG}", "--points", "1000"], repeats=3)
    t_api, _ = best(lambda: frequency_response(linearize(_design(BIG)), grid), 3)
    return [
        Row(f"bode --points 1000, N = {BIG:,}", "CLI", f"{t_cli:.3g} s", "< 10 s",
            t_cli < 10, base, t_base / t_cli),
        Row(f"bode --points 1000, N = {BIG:,}", "API", f"{t_api:.3g} s", "< 10 s",
            t_api < 10, base, t_base / t_api, "linearize + frequency_response + markers"),
    ]


def _simulate_rows() -> list[Row]:
    from scipy.integrate import odeint

    import cellact.analysis.simulate as sim_mod

    n = 100
    design = _design(n)
    signal = chirp(1.0, EXPERIMENT_CHIRP["f_start"], EXPERIMENT_CHIRP["f_end"],
                   EXPERIMENT_CHIRP["v_min"], EXPERIMENT_CHIRP["v_max"])

    def lsoda(rhs, x0, t, rtol, atol, hmax, progress, share):  # noqa: ANN001, ANN202, ARG001
        return odeint(rhs, x0, t, tfirst=True, rtol=rtol, atol=atol, hmax=hmax,
                      mxstep=100000)

    ours = sim_mod._integrate
    sim_mod._integrate = lsoda
    try:
        t_base, _ = best(lambda: simulate(design, signal, 1.0, 5000), 1)
    finally:
        sim_mod._integrate = ours
    base = f"same run with LSODA (odeint, the old integrator) {t_base:.3g} s"
    t_cli = run_cli(["simulate", "--set", f"chain.units={n}", "--input", "chirp",
                     "--duration", "1 s"])
    t_api, _ = best(lambda: simulate(design, signal, 1.0, 5000), 1)
    return [
        Row(f"simulate chirp 1 s, N = {n}", "CLI", f"{t_cli:.3g} s", "< 30 s", t_cli < 30,
            base, t_base / t_cli, "nonlinear + linear, DOP853"),
        Row(f"simulate chirp 1 s, N = {n}", "API", f"{t_api:.3g} s", "< 30 s", t_api < 30,
            base, t_base / t_api, "nonlinear + linear, DOP853"),
    ]


def _growth_rows() -> list[Row]:
    """Cost against N: time per unit at N = 10², 10³, 10⁴; O(N) within a factor 2 means
    the time per unit at N grows at most 2x from the N before it (fixed costs make small N
    dearer per unit, never cheaper)."""
    out: list[Row] = []
    grid = log_grid(0.3, 500.0, 1000)
    cases = {
        "modes --lowest 20": (
            lambda n: ["modes", "--lowest", "20", "--set", f"chain.units={n}"],
            lambda n: analyze_modes(linearize(_design(n)), lowest=20)),
        "bode --points 1000": (
            lambda n: ["bode", "--set", f"chain.units={n}", "--points", "1000"],
            lambda n: frequency_response(linearize(_design(n)), grid)),
    }
    for case, (cli_args, api) in cases.items():
        for path in ("CLI", "API"):
            per_unit: dict[int, float] = {}
            for n in (100, 1000, BIG):
                if path == "CLI":
                    t = run_cli(cli_args(n), repeats=2)
                else:
                    t, _ = best(lambda n=n, api=api: api(n), 3)
                per_unit[n] = t / n
            first = per_unit[100]
            for n, value in per_unit.items():
                prev = per_unit.get(n // 10)
                met = prev is None or value <= 2 * prev
                out.append(Row(f"{case}: cost per unit, N = {n:,}", path,
                               f"{value * 1e6:.3g} µs/unit", "O(N) within 2x", met,
                               f"N = 100: {first * 1e6:.3g} µs/unit", first / value,
                               f"{value * n:.3g} s in all"))
    return out


def rows() -> list[Row]:
    """Every row of the long-chain benchmarks."""
    return _modes_rows() + _bode_rows() + _simulate_rows() + _growth_rows()


if __name__ == "__main__":
    for r in rows():
        ratio = "" if r.ratio is None else f"{r.ratio:.3g}x"
        print(f"{r.case:<42} {r.path:<4} {r.value:>16} {r.target:>16} "
              f"{'yes' if r.met else 'NO':<4} {ratio:>8}  {r.baseline}  {r.note}")
