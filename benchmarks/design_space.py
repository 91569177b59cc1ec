"""The design-space engine: designs per second through the API and whole CLI sweeps.

Rows (each beside a baseline run in this process, with the ratio):

* the first two natural frequencies of single-unit designs through the API
  (:func:`cellact.analysis.design_space.evaluate`, statics off), against a per-design
  ``scipy.linalg.eigh`` loop on the same 2 x 2 matrices: >= 1e7 designs/s, >= 150x;
* the same with the statics (stroke, force, stiffness, stress, flags): >= 1e6 designs/s,
  against the per-design ``analyze_statics`` + ``analyze_modes`` of each design;
* ``cellact sweep`` of 1000 x 1000 designs to NetCDF, the whole command: < 20 s, beside
  the library's ``sweep`` to NetCDF in this process and the old per-design path
  extrapolated from 200 designs;
* ``cellact sweep`` of 10⁸ designs (10000 x 10000) to Zarr with ``--workers 2`` against
  ``--workers 1``: peak memory of the whole process tree < 2 GiB and >= 1.6x, and the same
  through the library (:func:`benchmarks.scale_out.zarr_rows` with the real engine).

Run alone: ``python benchmarks/design_space.py [DESIGNS_FOR_ZARR]``.
"""

from __future__ import annotations

import functools
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.linalg as sl
from common import CELLACT, Row, best, run_cli
from scale_out import GiB, PeakMemory, zarr_rows

from cellact import designs
from cellact.analysis.design_space import evaluate
from cellact.analysis.modes import analyze_modes
from cellact.analysis.sweep import SweepChunk, parse_axis, result_schema
from cellact.analysis.sweep import sweep as sweep_api
from cellact.design.batch import DesignBatch
from cellact.design.paths import with_values
from cellact.dynamics.formulations import linearize
from cellact.dynamics.parameters import unit_cell, unit_parameters
from cellact.statics.performance import analyze_statics

__all__ = ["rows"]

PROTOTYPE = designs.paper_prototype()
THETA = "layer2.theta0=5 deg..12 deg"
K_X = "layer2.k_x=5 N/mm..50 N/mm"


def _values(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {"layer2.theta0": np.radians(rng.uniform(5.0, 12.0, n)),
            "layer2.k_x": rng.uniform(5e3, 5e4, n)}


def _eigh_loop_rate(values: dict[str, np.ndarray], count: int) -> float:
    """Designs/s of a plain per-design ``scipy.linalg.eigh`` on the same 2 x 2 (Y2, y_p1)
    matrices (built beforehand, not timed)."""
    cell = unit_cell(unit_parameters(DesignBatch(PROTOTYPE, {k: v[:count] for k, v in
                                                             values.items()}), drive=False))
    m, k = cell.mass()[:, 1:, 1:], cell.stiffness()[:, 1:, 1:]  # Y_1 is grounded
    t = time.perf_counter()
    for i in range(count):
        sl.eigh(k[i], m[i], eigvals_only=True)
    return count / (time.perf_counter() - t)


def _per_design_rate(values: dict[str, np.ndarray], count: int) -> float:
    """Designs/s of today's per-design path: statics and modes of each design object."""
    built = [with_values(PROTOTYPE, {k: float(v[i]) for k, v in values.items()})
             for i in range(count)]
    t = time.perf_counter()
    for d in built:
        analyze_statics(d)
        analyze_modes(linearize(d), lowest=2)
    return count / (time.perf_counter() - t)


def _api_rows() -> list[Row]:
    n = 2_000_000
    values = _values(n)
    evaluate(PROTOTYPE, {k: v[:1000] for k, v in values.items()})  # warm up
    t_freq, _ = best(lambda: evaluate(PROTOTYPE, values, modes=2, with_statics=False), 3)
    t_all, _ = best(lambda: evaluate(PROTOTYPE, values, modes=2), 3)
    eigh = _eigh_loop_rate(values, 20_000)
    per_design = _per_design_rate(values, 200)
    freq_rate, all_rate = n / t_freq, n / t_all
    return [
        Row("first two natural frequencies, single unit (statics off)", "API",
            f"{freq_rate:.3g} designs/s", ">= 1e7 designs/s, >= 150x",
            freq_rate >= 1e7 and freq_rate / eigh >= 150,
            f"scipy.linalg.eigh loop {eigh:.3g} designs/s", freq_rate / eigh,
            f"{n:,} designs in blocks of 65536; the zero and the value checks included"),
        Row("natural frequencies + statics, single unit", "API", f"{all_rate:.3g} designs/s",
            ">= 1e6 designs/s", all_rate >= 1e6,
            f"per-design analyze_statics + modes {per_design:.3g} designs/s",
            all_rate / per_design, "stroke, force, stiffness, stress, flat/yield flags"),
    ]


def _cli_sweep_rows() -> list[Row]:
    with tempfile.TemporaryDirectory(prefix="cellact-bench-") as folder:
        out = Path(folder) / "sweep.nc"
        t_cli = run_cli(["sweep", "--vary", f"{THETA}:1000", "--vary", f"{K_X}:1000",
                         "-o", str(out)], cwd=folder)
        size = out.stat().st_size
        out.unlink()
        axes = [parse_axis(PROTOTYPE, f"{THETA}:1000"), parse_axis(PROTOTYPE, f"{K_X}:1000")]
        t = time.perf_counter()
        sweep_api(PROTOTYPE, axes, output=out)
        t_api = time.perf_counter() - t
    old = _per_design_rate(_values(200, seed=1), 200)
    t_old = 1e6 / old
    return [Row("cellact sweep 1000 x 1000 to NetCDF (whole command)", "CLI",
                f"{t_cli:.3g} s", "< 20 s", t_cli < 20,
                f"per-design path ~{t_old:.3g} s (extrapolated)", t_old / t_cli,
                f"library sweep() in-process {t_api:.3g} s; file {size / 2**20:.0f} MiB")]


def _cli_zarr(shape: tuple[int, int], workers: int, folder: str) -> tuple[float, PeakMemory]:
    out = Path(folder) / f"w{workers}.zarr"
    args = [CELLACT, "sweep", "--vary", f"{THETA}:{shape[0]}", "--vary", f"{K_X}:{shape[1]}",
            "-o", str(out), "--workers", str(workers)]
    with PeakMemory() as mem:
        t = time.perf_counter()
        done = subprocess.run(args, cwd=folder, capture_output=True, text=True, timeout=3600)
        seconds = time.perf_counter() - t
    if done.returncode:
        raise RuntimeError(f"{' '.join(args)}: {done.stderr.strip()[-500:]}")
    return seconds, mem


def _cli_zarr_rows(designs: int) -> list[Row]:
    side = math.isqrt(designs)
    shape = (side, designs // side)
    n = math.prod(shape)
    with tempfile.TemporaryDirectory(prefix="cellact-bench-") as folder:
        t1, m1 = _cli_zarr(shape, 1, folder)
        t2, m2 = _cli_zarr(shape, 2, folder)
    case = f"cellact sweep {shape[0]} x {shape[1]} ({n:.0e}) to Zarr"
    return [
        Row(f"{case}, --workers 2", "CLI", f"{t2:.3g} s ({n / t2:.3g} designs/s)",
            ">= 1.6x --workers 1", t1 / t2 >= 1.6, f"--workers 1 {t1:.3g} s", t1 / t2,
            f"2 workers: {m2.cpu()}; 1 worker: {m1.cpu()}"),
        Row(f"{case}, peak memory of the process tree", "CLI", f"{m2.peak / GiB:.2f} GiB",
            "< 2 GiB", m2.peak < 2 * GiB, "", None,
            f"--workers 1: {m1.peak / GiB:.2f} GiB"),
    ]


def _engine_factory(plan):  # noqa: ANN001, ANN202
    """The real sweep chunk over ``plan`` (a 2-axis grid) and its schema, for zarr_rows."""
    axes = [parse_axis(PROTOTYPE, f"{THETA}:{plan.shape[0]}"),
            parse_axis(PROTOTYPE, f"{K_X}:{plan.shape[1]}")]
    keys = tuple(a.key for a in axes)
    coords = {a.key: (a.key, a.values, {"units": a.unit}) for a in axes}
    schema = result_schema(keys, coords, 4, {"design": PROTOTYPE.name})
    return SweepChunk(PROTOTYPE, keys, tuple(a.values for a in axes), plan, 4), schema


def rows(zarr_designs: int = 10**8) -> list[Row]:
    """Every row of this module."""
    out = _api_rows() + _cli_sweep_rows()
    out += _cli_zarr_rows(zarr_designs)
    out += zarr_rows(functools.partial(_engine_factory), zarr_designs, what=" (the engine)")
    return out


if __name__ == "__main__":
    for row in rows(int(float(sys.argv[1])) if len(sys.argv) > 1 else 10**8):
        print(row)
