"""Tolerance propagation: manufacturing scatter of design values, through the whole model.

Each varied value is a nominal and a tolerance (``layer2.flexure.thickness = 0.1 mm ±
0.01 mm``), drawn ``normal`` (the tolerance is three standard deviations: 99.7 % of parts
inside it) or ``uniform`` (the tolerance is the limit). The draws are Saltelli's extension
of a scrambled Sobol' sequence (SALib), so that the same evaluations give the
distribution of every output and its global sensitivity indices: Sobol' first-order
(S1: the share of an output's variance a value causes alone) and total (ST: with all its
interactions). The designs are evaluated by the design-space engine in chunks, like a
sweep (:mod:`cellact.analysis.sweep`), in this process or on Dask, with identical results.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cellact.analysis.design_space import STATUS, evaluate
from cellact.analysis.sweep import MAX_MEMORY_RESULT, _sink, check_run, result_schema
from cellact.design.chain import Design
from cellact.design.paths import field_at
from cellact.errors import DesignError
from cellact.units import KINDS, parse_number, parse_quantity

__all__ = ["Tolerance", "parse_tolerance", "parse_band", "sample", "SampleResult",
           "DISTRIBUTIONS", "PERCENTILES", "MAX_BASE_SAMPLES", "MIN_SOBOL_SAMPLES"]

DISTRIBUTIONS = ("normal", "uniform")
#: The percentiles reported of each output.
PERCENTILES = (5, 50, 95)
#: Base samples at most (2^16): the Saltelli matrix is built whole, N (D + 2) rows, and
#: the Sobol' analysis resamples it 100 times.
MAX_BASE_SAMPLES = 2**16
#: Base samples below which Sobol' indices are not estimated (they would be noise).
MIN_SOBOL_SAMPLES = 64

_PLUS_MINUS = re.compile(r"^(?P<nominal>.+?)\s*(?:±|\+/-|\+-)\s*(?P<tol>.+)$")
_BAND = re.compile(r"^\s*mode\s*(?P<mode>\d+)\s*=\s*(?P<lo>.+?)\s*\.\.\s*(?P<hi>.+?)\s*$")


@dataclass(frozen=True)
class Tolerance:
    """A design value with its scatter: key path, nominal and tolerance (SI)."""

    key: str
    nominal: float
    tolerance: float
    unit: str
    display: str


def parse_tolerance(design: Design, spec: str) -> Tolerance:
    """``KEY=NOMINAL ± TOL`` (also ``+-`` or ``+/-``); TOL with the value's unit or in %.

    >>> from cellact import designs
    >>> t = parse_tolerance(designs.paper_prototype(), "layer2.k_x=12 N/mm ± 5 %")
    >>> t.nominal, round(t.tolerance, 9)
    (12000.0, 600.0)
    """
    key, sep, text = spec.partition("=")
    key = key.strip()
    m = _PLUS_MINUS.match(text.strip().strip('"'))
    if not sep or not m:
        raise DesignError(f"--vary {spec!r}: expected KEY=NOMINAL ± TOL, e.g. "
                          "layer2.flexure.thickness=\"0.1 mm ± 0.01 mm\"")
    _, spec_ = field_at(design, key)
    if spec_.role not in ("quantity", "number"):
        raise DesignError(f"--vary {key}: only a physical quantity or a number can scatter")
    nominal_text, tol_text = m.group("nominal").strip(), m.group("tol").strip()

    def read(raw: str, what: str) -> float:
        if spec_.role == "number":
            return parse_number(raw, f"--vary {key} {what}")
        assert spec_.kind is not None
        return parse_quantity(raw, spec_.kind, f"--vary {key} {what}")

    nominal = read(nominal_text, "nominal")
    if tol_text.endswith("%"):
        tolerance = abs(nominal) * parse_number(tol_text[:-1], f"--vary {key} tolerance (%)") \
            / 100
    else:
        tolerance = read(tol_text, "tolerance")
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise DesignError(f"--vary {key}: tolerance {tol_text!r}: expected more than zero")
    unit = KINDS[spec_.kind].si if spec_.kind else "1"
    display = KINDS[spec_.kind].display if spec_.kind else "1"
    return Tolerance(key, nominal, tolerance, unit, display)


def parse_band(text: str) -> tuple[int, float, float]:
    """``modeK=LOW..HIGH`` (a unit on either end, Hz when none): (K, low, high) in Hz."""
    m = _BAND.match(text.strip().strip('"'))
    if not m:
        raise DesignError(f"--band {text!r}: expected modeK=LOW..HIGH, e.g. "
                          "\"mode1=28 Hz..36 Hz\"")
    hi_text = m.group("hi")
    unit = hi_text.split()[-1] if len(hi_text.split()) > 1 else "Hz"

    def read(raw: str) -> float:
        raw = raw.strip()
        try:
            float(raw)
            raw = f"{raw} {unit}"
        except ValueError:
            pass
        return parse_quantity(raw, "frequency", f"--band {text}")

    lo, hi, mode = read(m.group("lo")), read(hi_text), int(m.group("mode"))
    if mode < 1 or not lo < hi:
        raise DesignError(f"--band {text!r}: expected a mode from 1 and LOW < HIGH")
    return mode, lo, hi


def _problem(tolerances: Sequence[Tolerance], distribution: str) -> dict[str, Any]:
    """SALib's problem: normal as [mean, σ = TOL/3], uniform as [low, high]."""
    if distribution == "normal":
        bounds = [[t.nominal, t.tolerance / 3] for t in tolerances]
        dists = ["norm"] * len(tolerances)
    else:
        bounds = [[t.nominal - t.tolerance, t.nominal + t.tolerance] for t in tolerances]
        dists = ["unif"] * len(tolerances)
    return {"num_vars": len(tolerances), "names": [t.key for t in tolerances],
            "bounds": bounds, "dists": dists}


@functools.lru_cache(maxsize=2)
def _saltelli(problem: tuple, base: int, seed: int) -> NDArray[np.float64]:
    """The Saltelli matrix (N (D + 2), D), built once per process (the chunks of a worker
    share it); ``problem`` as a hashable tuple of (name, bounds, dist)."""
    from SALib.sample import sobol

    names, bounds, dists = zip(*problem, strict=True)
    spec = {"num_vars": len(names), "names": list(names), "bounds": [list(b) for b in bounds],
            "dists": list(dists)}
    return sobol.sample(spec, base, calc_second_order=False, scramble=True, seed=seed)


def _key(problem: Mapping[str, Any]) -> tuple:
    return tuple((n, tuple(b), d) for n, b, d in zip(problem["names"], problem["bounds"],
                                                     problem["dists"], strict=True))


@dataclass(frozen=True)
class SampleChunk:
    """The chunk function of a sample: rows ``plan.flat(i)`` of the Saltelli matrix,
    evaluated (picklable; every process builds the same matrix from the seed)."""

    design: Design
    problem: tuple
    base: int
    seed: int
    plan: Any
    modes: int
    voltage: float | None = None

    def __call__(self, i: int) -> dict[str, NDArray[Any]]:
        start, stop = self.plan.flat(i)
        rows = _saltelli(self.problem, self.base, self.seed)[start:stop]
        names = [name for name, _, _ in self.problem]
        out = evaluate(self.design, {k: rows[:, j] for j, k in enumerate(names)},
                       modes=self.modes, voltage=self.voltage)
        for j, k in enumerate(names):
            out[k] = rows[:, j].copy()
        return out


@dataclass(frozen=True)
class SampleResult:
    """A tolerance study.

    ``percentiles``: output -> {"5", "50", "95"} (SI); ``probabilities``: event -> its
    probability; ``sobol``: output -> value -> {"S1", "ST", "S1_conf", "ST_conf"} (None
    when the output is constant, invalid points leave the estimate undefined, or there are
    fewer than :data:`MIN_SOBOL_SAMPLES` base samples); ``dataset``: every evaluated design
    (dimension ``sample``).
    """

    samples: int
    base_samples: int
    distribution: str
    seed: int
    tolerances: tuple[Tolerance, ...]
    percentiles: dict[str, dict[str, float]]
    probabilities: dict[str, float]
    sobol: dict[str, dict[str, dict[str, float]] | None]
    unusable: dict[str, int]
    dataset: Any = field(repr=False, default=None)


def _outputs(ds: Any, modes: int) -> dict[str, NDArray[np.float64]]:
    """The scalar outputs a tolerance study reports, each (samples,)."""
    freqs = np.asarray(ds["natural_frequency"].values)
    out = {f"mode{k}": freqs[:, k - 1] for k in range(1, modes + 1)
           if np.isfinite(freqs[:, k - 1]).any()}  # a single unit has two modes
    for name in ("free_displacement", "blocked_force", "hinge_stress"):
        out[name] = np.asarray(ds[name].values)
    return out


def sample(design: Design, tolerances: Sequence[Tolerance], distribution: str = "normal",
           samples: int = 1024, seed: int = 0,
           bands: Sequence[tuple[int, float, float]] = (), modes: int = 4,
           voltage: float | None = None, output: str | Path | None = None,
           workers: int | None = None, scheduler: str | None = None,
           overwrite: bool = False, progress: Callable[[int, int], None] | None = None,
           chunk_size: int | None = None, memory_limit: float = MAX_MEMORY_RESULT
           ) -> SampleResult:
    """Propagate tolerances through the statics and the natural frequencies.

    Parameters
    ----------
    design : Design
    tolerances : sequence of Tolerance
        The scattered values (:func:`parse_tolerance`).
    distribution : ``"normal"`` or ``"uniform"``
    samples : int
        Base samples N, rounded up to a power of two (the Sobol' sequence's balance);
        N (D + 2) designs are evaluated.
    seed : int
        Seed of the scrambled sequence: the same seed, the same designs.
    bands : sequence of (mode, low, high)
        Bands (Hz) whose leaving is counted (:func:`parse_band`).
    modes, voltage, output, workers, scheduler, overwrite, progress, chunk_size
        As for :func:`cellact.analysis.sweep.sweep`.
    """
    from SALib.analyze import sobol

    from cellact.backends import DEFAULT_TARGET, ChunkPlan, map_chunks

    if distribution not in DISTRIBUTIONS:
        raise DesignError(f"--distribution {distribution!r}: expected one of "
                          f"{', '.join(DISTRIBUTIONS)}")
    if not tolerances:
        raise DesignError("sample: give at least one --vary KEY=\"NOMINAL ± TOL\"")
    if len({t.key for t in tolerances}) != len(tolerances):
        raise DesignError("--vary: each key may be varied once")
    if not 1 <= samples <= MAX_BASE_SAMPLES:
        raise DesignError(f"--samples {samples}: expected from 1 to {MAX_BASE_SAMPLES:,}")
    if seed < 0:
        raise DesignError(f"--seed {seed}: expected a whole number of 0 or more")
    for mode, _, _ in bands:
        if mode > modes:
            raise DesignError(f"--band mode{mode}: only the lowest {modes} modes are "
                              "computed (--modes)")
    base = 1 << max(0, math.ceil(math.log2(samples)))
    problem = _problem(tolerances, distribution)
    key = _key(problem)
    total = base * (len(tolerances) + 2)
    check_run(total, modes, output, workers, scheduler, memory_limit)
    plan = ChunkPlan((total,), chunk_size or DEFAULT_TARGET)
    attrs = {"design": design.name, "formulation": "derived", "distribution": distribution,
             "seed": seed, "base_samples": base,
             "tolerances": "; ".join(f"{t.key} = {t.nominal!r} ± {t.tolerance!r} {t.unit}"
                                     for t in tolerances),
             "normal": "the tolerance is three standard deviations"}
    inputs = {t.key: (("sample",), "f8", {"units": t.unit, "display_units": t.display,
                                          "long_name": f"sampled {t.key}"})
              for t in tolerances}
    schema = result_schema(("sample",), {}, modes, attrs, inputs)  # no index: 8 B a design
    sink = _sink(output, schema, "sample", overwrite)
    task = SampleChunk(design, key, base, seed, plan, modes, voltage)
    ds = map_chunks(task, plan, sink=sink, workers=workers, scheduler=scheduler,
                    progress=progress)
    status = np.asarray(ds["status"].values)
    usable = status == 0
    outputs = _outputs(ds, modes)
    percentiles = {}
    for name, values in outputs.items():
        kept = values[usable]
        percentiles[name] = {str(p): (float(np.percentile(kept, p)) if kept.size else math.nan)
                             for p in PERCENTILES}
    probabilities = {"unusable": float(np.mean(~usable))}
    for name, (bit, _) in STATUS.items():
        probabilities[name] = float(np.mean((status & bit) != 0))
    for mode, lo, hi in bands:
        if f"mode{mode}" not in outputs:
            raise DesignError(f"--band mode{mode}: the design has only "
                              f"{sum(k.startswith('mode') for k in outputs)} modes")
        f = outputs[f"mode{mode}"]
        known = np.isfinite(f)
        probabilities[f"mode{mode} outside {lo:g} Hz..{hi:g} Hz"] = float(
            np.mean((f[known] < lo) | (f[known] > hi))) if known.any() else math.nan
    indices: dict[str, dict[str, dict[str, float]] | None] = {}
    for name, values in outputs.items():
        if base < MIN_SOBOL_SAMPLES or not np.all(np.isfinite(values)) or np.ptp(values) == 0:
            indices[name] = None
            continue
        s = sobol.analyze(problem, values, calc_second_order=False, print_to_console=False,
                          seed=seed)
        indices[name] = {t.key: {"S1": float(s["S1"][j]), "ST": float(s["ST"][j]),
                                 "S1_conf": float(s["S1_conf"][j]),
                                 "ST_conf": float(s["ST_conf"][j])}
                         for j, t in enumerate(tolerances)}
    counts = {name: int(np.count_nonzero(status & bit)) for name, (bit, _) in STATUS.items()}
    return SampleResult(samples=total, base_samples=base, distribution=distribution, seed=seed,
                        tolerances=tuple(tolerances), percentiles=percentiles,
                        probabilities=probabilities, sobol=indices, unusable=counts,
                        dataset=ds)

