"""Fitting the physical model to a measured frequency response (Sec. IV-B).

Weighted least squares (``scipy.optimize.least_squares``) on the logarithm of each free
parameter, within bounds, of either the complex response relative to its magnitude,
r = w (H_model - H_meas)/|H_meas|, or the log magnitude and phase. Dividing by the measured
|H_meas| biases the fit where noise is comparable to the response (a line the noise makes
larger weighs less, so the fitted gain and damping come out low: 6.5 % and 30 % in the
tests, for a mode at 891 Hz under sensor noise); so the complex fit, once converged, is
polished with the normalisation held at the fitted model's |H| instead, which weighs every
line independently of its noise. The default weight is the
paper's: 1 within half a decade above and below each resonant peak of the measurement, 0
elsewhere; user bands and coherence weighting (w ← w γ²) are options. Confidence
intervals come from the Jacobian at the solution: cov = s² (JᵀJ)⁻¹ with
s² = SSR / (m - p), 95 % from Student's t, mapped back from the logarithms. Beside them, for
records estimated from time data, a bootstrap over the Welch segments
(:func:`bootstrap_values`): each segment's output spectrum is split into what the estimate
explains and a remainder, E_s = Y_s − Ĥ X_s; the remainders are drawn with replacement, in
runs of overlapping neighbours (a moving-block bootstrap), the FRF re-estimated from the
segments' own inputs, and the fit moved by one Gauss–Newton step from the solution; the
2.5 and 97.5 percentiles are the interval. Drawing remainders rather than whole segments
keeps each segment's input, which a swept sine spends on one band at a time (resampling
whole segments of a chirp would drop bands from the estimate). The Jacobian interval
assumes independent residuals of the stated model; the bootstrap's carries the estimator's
own scatter, its leakage included, and is the one to trust when they differ. Neither holds
the fit's own bias of order σ² (docs/identification.md).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares
from scipy.signal import find_peaks
from scipy.stats import qmc
from scipy.stats import t as student_t

from cellact.analysis.frequency import frequency_response
from cellact.analysis.modes import analyze_modes
from cellact.analysis.stabilization import stabilization_diagram
from cellact.analysis.tune import Target, match_frequencies, starts_and_bounds
from cellact.design.chain import Design
from cellact.design.paths import resolve_parameter, with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import DesignError, ModelError
from cellact.measure.records import FRFRecord

__all__ = ["FitResult", "FitRecord", "fit_model", "peak_weights", "resolve_parameter", "LOCAL_RUNS",
           "ALTERNATIVE_COST", "SCREEN_EVALUATIONS", "bootstrap_values"]

#: Local fits run from this many of the starting points, those of lowest cost.
LOCAL_RUNS = 3
#: A local minimum whose cost is within this factor of the best's is listed beside it.
ALTERNATIVE_COST = 1.5
#: Function evaluations of a screening fit; the promising ones then run to convergence.
SCREEN_EVALUATIONS = 40
#: Spectral values (resamples x segments x lines) a bootstrap holds at once.
BOOTSTRAP_CHUNK = 2_000_000


@dataclass(frozen=True)
class FitResult:
    """Fitted values with 95 % intervals, their correlation, and the fit's quality.

    With several records (a joint fit), ``weights``, ``measured_peaks_hz`` and
    ``model_response`` are the first record's; ``model_responses`` holds each record's.
    ``bootstrap_ci95`` is the interval of the bootstrap over Welch segments (None when no
    record kept its segments, e.g. FRFs read from files, or ``bootstrap=0``).
    ``start`` says where the best local fit started (``design``, ``measured modes`` or
    ``hypercube``), ``starts`` how many local fits ran; ``alternatives`` holds the other
    local minima that fit nearly as well: (values, cost relative to the best).
    """

    design: Design
    names: tuple[str, ...]
    initial: tuple[float, ...]
    values: tuple[float, ...]
    ci95: tuple[tuple[float, float], ...]
    correlation: NDArray[np.float64]
    residual_rms: float
    weights: NDArray[np.float64]
    natural_frequencies_before_hz: NDArray[np.float64]
    natural_frequencies_after_hz: NDArray[np.float64]
    measured_peaks_hz: NDArray[np.float64]
    model_response: NDArray[np.complex128]
    evaluations: int
    seconds: float
    start: str = "design"
    starts: int = 1
    alternatives: tuple[tuple[tuple[float, ...], float], ...] = ()
    model_responses: tuple[NDArray[np.complex128], ...] = ()
    bootstrap_ci95: tuple[tuple[float, float], ...] | None = None
    bootstrap_samples: int = 0


@dataclass(frozen=True)
class FitRecord:
    """One measured FRF of a joint fit and the design values that are its own (key paths
    or short names, SI), e.g. ``{"load.wing_mass": 0.22e-3}``."""

    frf: FRFRecord
    values: Mapping[str, float] = field(default_factory=dict)


def peak_weights(freqs: NDArray[np.float64], response: NDArray[np.complex128],
                 decades: float = 0.5) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The paper's weighting: 1 within ``decades`` of each resonant peak, 0 elsewhere.

    Peaks are maxima of log10 |H| with a prominence of half a decade, away (0.05 decade)
    from the band's ends.
    """
    logmag = np.log10(np.abs(response))
    peaks, _ = find_peaks(logmag, prominence=0.5)
    edge = 10**0.05  # maxima at the band's ends are the estimate's edges, not resonances
    peaks = peaks[(freqs[peaks] > freqs[0] * edge) & (freqs[peaks] < freqs[-1] / edge)]
    w = np.zeros_like(freqs)
    for p in peaks:
        w[np.abs(np.log10(freqs / freqs[p])) <= decades] = 1.0
    if not np.any(w):
        w[:] = 1.0
    return w, freqs[peaks]


def fit_model(design: Design, frf: FRFRecord | Sequence[FitRecord], parameters: Sequence[str],
              bounds: Mapping[str, tuple[float, float]] | None = None,
              bands: Sequence[tuple[float, float]] | None = None, use_coherence: bool = False,
              objective: str = "complex", formulation: str = "derived",
              input: str = "voltage", output: str = "output", multistart: int = 8,
              seed: int = 0, bootstrap: int = 200, through_estimator: bool = True
              ) -> FitResult:
    """Fit ``parameters`` of ``design`` to a measured FRF (output/input, SI), or jointly to
    several records (:class:`FitRecord`) that share the fitted values and each have their
    own values of others (the paper's three wing masses, Sec. V-B).

    The starting points are the design's values, the values whose modes are the measured
    ones, and ``multistart`` points of a Latin hypercube in log space (``seed``); local fits
    run from the :data:`LOCAL_RUNS` of lowest cost. The best fit is kept, and others that fit
    nearly as well at other values are listed in :attr:`FitResult.alternatives`.
    ``bootstrap`` resamples of the records' Welch segments give
    :attr:`FitResult.bootstrap_ci95` (module docstring). With ``through_estimator``, a record
    estimated from time data is compared with the model passed through the same estimate
    (:class:`cellact.measure.frf.WelchEstimate`), which removes the estimate's leakage bias;
    ``model_response`` is then that estimate of the model.

    Raises
    ------
    ModelError
        When the optimiser does not converge, or the data cannot identify the parameters
        (a singular Jacobian, or intervals wider than the values).
    """
    started = time.perf_counter()
    if objective not in ("complex", "logmag_phase"):
        raise DesignError(f"objective {objective!r}: expected complex or logmag_phase")
    if not parameters:
        raise DesignError("fit: give at least one parameter (--fit k_x,k_y)")
    keys = [resolve_parameter(design, p) for p in parameters]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise DesignError(f"--fit: {twice[0]} is named twice")
    _check_mode_ratios(design, keys, formulation)
    records = [FitRecord(frf)] if isinstance(frf, FRFRecord) else list(frf)
    if not records:
        raise DesignError("fit: give at least one record")
    own = [{resolve_parameter(design, k): float(v) for k, v in r.values.items()}
           for r in records]
    for values in own:
        shared = sorted(set(values) & set(keys))
        if shared:
            raise DesignError(f"fit: {shared[0]} is both fitted and given per record")
    designs = [with_values(design, values) if values else design for values in own]
    weights, peaks_of = [], []
    for r in records:
        f, h_meas = r.frf.frequency_hz, r.frf.response
        if bands:
            w = np.zeros_like(f)
            for band_lo, band_hi in bands:
                w[(f >= band_lo) & (f <= band_hi)] = 1.0
            _, peaks = peak_weights(f, h_meas)
        else:
            w, peaks = peak_weights(f, h_meas)
        if use_coherence and r.frf.coherence is not None:
            w = w * r.frf.coherence
        weights.append(w)
        peaks_of.append(peaks)
    if sum(np.count_nonzero(w) for w in weights) <= len(keys):
        raise ModelError("fit: too few weighted frequencies for the parameters")
    x0, lo, hi = starts_and_bounds(design, keys, bounds, 20.0, "--fit")
    sws = [np.sqrt(w) for w in weights]

    estimates = [r.frf.estimate if through_estimator else None for r in records]

    def models(logx: NDArray[np.float64]) -> list[NDArray[np.complex128]]:
        values = dict(zip(keys, np.exp(logx), strict=True))
        out = []
        for d, r, est in zip(designs, records, estimates, strict=True):
            model = linearize(with_values(d, values), formulation)
            grid = r.frf.frequency_hz if est is None else est.grid_hz
            h = frequency_response(model, grid, input, output, markers=False).response[0]
            out.append(h if est is None else est.apply(h))
        return out

    # |H| that normalises the complex residual: the measured one while searching, then the
    # best model's, held fixed (module docstring, "noise")
    scales = [np.abs(r.frf.response) for r in records]

    def residuals(logx: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.concatenate([_residual(h, r.frf.response, sw, objective, scale)
                               for h, r, sw, scale in zip(models(logx), records, sws, scales,
                                                          strict=True)])

    log_lo, log_hi = np.log(lo), np.log(hi)

    def local(start: NDArray[np.float64], evaluations: int) -> Any:
        return least_squares(residuals, start, bounds=(log_lo, log_hi), x_scale=1.0,
                             diff_step=1e-6, xtol=1e-10, ftol=1e-10, gtol=1e-10,
                             max_nfev=evaluations)

    # screen the starts of lowest cost with short local fits, then finish each distinct
    # minimum that fits nearly as well as the best
    starts = _starts(designs[0], records[0].frf, keys, x0, lo, hi, formulation, output,
                     multistart, seed)
    costs = [0.5 * float(np.sum(residuals(x) ** 2)) for _, x in starts]
    chosen = sorted(range(len(starts)), key=lambda i: costs[i])[:LOCAL_RUNS]
    screened = sorted(((starts[i][0], local(starts[i][1], SCREEN_EVALUATIONS))
                       for i in chosen), key=lambda run: run[1].cost)
    runs = [(how, r if r.status > 0 else local(r.x, 300)) for how, r in screened
            if r.cost <= ALTERNATIVE_COST * screened[0][1].cost]
    converged = sorted(((how, r) for how, r in runs if r.status > 0),
                       key=lambda run: run[1].cost)
    if not converged:
        raise ModelError(f"fit did not converge from any of {len(runs)} starts: "
                         f"{runs[0][1].message}")
    start_how, sol = converged[0]
    alternatives = _alternatives(converged, keys)
    runs = screened + runs
    if objective == "complex":
        scales = [np.abs(h) for h in models(sol.x)]
        polished = local(sol.x, 300)
        runs.append((start_how, polished))
        if polished.status > 0:
            sol = polished
    p = len(keys)
    jtj = sol.jac.T @ sol.jac
    if np.linalg.cond(jtj) > 1e12:
        raise ModelError(f"fit: {', '.join(keys)} cannot be told apart by these data (the "
                         "Jacobian is singular); fit fewer parameters or weight other bands")
    dof = int(max(2 * sum(int(np.count_nonzero(sw)) for sw in sws) - p, 1))
    s2 = float(sol.fun @ sol.fun) / dof
    cov = s2 * np.linalg.inv(jtj)
    sd = np.sqrt(np.diag(cov))
    tq = float(student_t.ppf(0.975, dof))
    values = np.exp(sol.x)
    ci = tuple((float(math.exp(x - tq * s)), float(math.exp(x + tq * s)))
               for x, s in zip(sol.x, sd, strict=True))
    if np.any(tq * sd > math.log(10)):
        worst = keys[int(np.argmax(sd))]
        raise ModelError(f"fit: {worst} is not identifiable from these data (its 95 % "
                         "interval spans more than a factor of 10)")
    at_bound = [k for k, x, a, b in zip(keys, sol.x, np.log(lo), np.log(hi), strict=True)
                if min(x - a, b - x) < 1e-6]
    if at_bound:
        raise ModelError(f"fit: {', '.join(at_bound)} ended on a bound; widen --bounds or "
                         "check the data")
    corr = cov / np.outer(sd, sd)
    fitted = with_values(design, dict(zip(keys, values, strict=True)))
    best = models(sol.x)
    boot = bootstrap_values(records, best, sws, objective, sol.x, sol.jac, bootstrap, seed,
                            scales)
    boot_ci = None if boot is None else tuple(
        (float(a), float(b)) for a, b in np.percentile(boot, [2.5, 97.5], axis=0).T)
    return FitResult(
        design=fitted, names=tuple(keys), initial=tuple(x0), values=tuple(map(float, values)),
        ci95=ci, correlation=corr, residual_rms=float(np.sqrt(s2)), weights=weights[0],
        natural_frequencies_before_hz=analyze_modes(linearize(design, formulation))
        .natural_frequencies_hz,
        natural_frequencies_after_hz=analyze_modes(linearize(fitted, formulation))
        .natural_frequencies_hz,
        measured_peaks_hz=peaks_of[0], model_response=best[0],
        evaluations=sum(int(r.nfev) for _, r in runs) + len(starts),
        seconds=time.perf_counter() - started, start=start_how, starts=len(runs),
        alternatives=alternatives, model_responses=tuple(best), bootstrap_ci95=boot_ci,
        bootstrap_samples=0 if boot is None else len(boot),
    )


def _check_mode_ratios(design: Design, keys: Sequence[str], formulation: str) -> None:
    """Refuse the damping ratio of a mode the model does not have (``zeta_50`` of a model
    with 2 modes), which no data could identify."""
    from cellact.design.paths import element_of

    ratios = {key: e[1] for key in keys
              if (e := element_of(design, key)) is not None and e[0].endswith("mode_ratios")}
    if not ratios:
        return
    modes = linearize(design, formulation).ndof  # one linearisation for all of them
    for key, index in ratios.items():
        if index >= modes:
            raise DesignError(f"--fit {key}: the model has {modes} modes; expected zeta_1 to "
                              f"zeta_{modes}")


def _block_length(frf: FRFRecord) -> int:
    """Segments that share samples with a segment, itself included: 2 at 50 % overlap, 4 at
    75 %, 1 without (2 when the estimate is not known)."""
    est = frf.estimate
    return 2 if est is None else math.ceil(est.nperseg / (est.nperseg - est.noverlap))


def _blocks(rng: np.random.Generator, count: int, length: int, samples: int
            ) -> NDArray[np.int64]:
    """Indices of a moving-block bootstrap: ``samples`` rows of ``count`` segment indices,
    made of runs of ``length`` adjacent segments from uniformly drawn starts (overlapping
    segments share their noise, which drawing them one by one would take as independent)."""
    length = min(length, count)
    blocks = -(-count // length)
    starts = rng.integers(0, count - length + 1, size=(samples, blocks))
    return (starts[:, :, None] + np.arange(length)).reshape(samples, -1)[:, :count]


def _residual(h: NDArray[np.complex128], h_meas: NDArray[np.complex128], sw: NDArray[np.float64],
              objective: str, scale: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """The weighted residual of one record (module docstring), the complex one relative to
    ``scale`` (default |h_meas|); ``h_meas`` may carry a batch of resamples on its first
    axis, the result then one row each."""
    if objective == "complex":
        res = sw * (h - h_meas) / (np.abs(h_meas) if scale is None else scale)
        return np.concatenate([res.real, res.imag], axis=-1)
    with np.errstate(divide="ignore"):
        dmag = np.log(np.abs(h)) - np.log(np.abs(h_meas))
    return np.concatenate([sw * dmag, sw * np.angle(h / h_meas)], axis=-1)


def bootstrap_values(records: Sequence[FitRecord], best: Sequence[NDArray[np.complex128]],
                     sws: Sequence[NDArray[np.float64]], objective: str,
                     logx: NDArray[np.float64], jac: NDArray[np.float64], samples: int,
                     seed: int, scales: Sequence[NDArray[np.float64]] | None = None
                     ) -> NDArray[np.float64] | None:
    """Fitted values refitted to ``samples`` bootstrap resamples of the Welch segments.

    For each resample b, the remainders E_s = Y_s − Ĥ X_s of every record's segments are
    drawn with replacement (module docstring), Y*_s = Ĥ X_s + E_{π(s)}, and the FRF
    re-estimated (H1 = ΣX̄Y*/Σ|X|², H2 = Σ|Y*|²/ΣXȲ*); the fit moves from the solution
    by one Gauss–Newton step with the solution's Jacobian J: δ_b = −(JᵀJ)⁻¹ Jᵀ r_b, r_b the
    residual of the best model against resample b (relative to ``scales``, each record's
    |H| the fit ended with). Returns (samples, parameters) values, or None when no record
    kept its segments.
    """
    if samples <= 0 or all(r.frf.segments is None for r in records):
        return None
    rng = np.random.default_rng(seed)
    parts = []
    scales = scales or [None] * len(records)  # type: ignore[list-item]
    for h, r, sw, scale in zip(best, records, sws, scales, strict=True):
        if r.frf.segments is None:  # an FRF read from a file: the same in every resample
            parts.append(np.broadcast_to(_residual(h, r.frf.response, sw, objective, scale),
                                         (samples, 2 * len(h))))
            continue
        fx, fy = r.frf.segments  # (segments, lines)
        rest = fy - r.frf.response * fx  # E_s
        drawn = _blocks(rng, fx.shape[0], _block_length(r.frf), samples)
        h_b = np.empty((samples, fx.shape[1]), dtype=complex)
        chunk = max(1, BOOTSTRAP_CHUNK // fx.size)  # resamples at a time: bounded memory
        for a in range(0, samples, chunk):
            fy_b = r.frf.response * fx + rest[drawn[a:a + chunk]]  # (chunk, segments, lines)
            if r.frf.estimator == "H2":
                h_b[a:a + chunk] = np.sum(np.abs(fy_b) ** 2, axis=1) / \
                    np.sum(fx * np.conj(fy_b), axis=1)
            else:
                h_b[a:a + chunk] = np.sum(np.conj(fx) * fy_b, axis=1) / \
                    np.sum(np.abs(fx) ** 2, axis=0)
        parts.append(_residual(h, h_b, sw, objective, scale))
    res = np.concatenate(parts, axis=1)  # (samples, residuals)
    step = np.linalg.lstsq(jac, -res.T, rcond=None)[0].T  # (samples, parameters)
    return np.exp(logx + step)


def _starts(design: Design, frf: FRFRecord, keys: Sequence[str], x0: Sequence[float],
            lo: Sequence[float], hi: Sequence[float], formulation: str, output: str,
            multistart: int, seed: int) -> list[tuple[str, NDArray[np.float64]]]:
    """Starting points (logarithms) of the local fits, each with how it was found: the
    design's values; the values whose modes are the measured ones (the stabilization
    diagram's modes, by the inverse eigenproblem of :func:`cellact.analysis.tune`); and
    ``multistart`` points of a Latin hypercube in log space within the bounds."""
    log_lo, log_hi = np.log(lo), np.log(hi)
    out = [("design", np.log(np.clip(x0, lo, hi)))]
    try:
        modes = stabilization_diagram(frf).modes_hz
    except ModelError:
        modes = np.array([])
    if len(modes) and output == "output":
        targets = [Target(k + 1, float(f)) for k, f in enumerate(modes)]
        targets += [Target(k + 1, float(f), "zero") for k, f in enumerate(_dips(frf))]
        try:
            sol = match_frequencies(design, targets, keys, x0, lo, hi, formulation,
                                    limits=False)
            out.append(("measured modes", np.clip(sol.x, log_lo, log_hi)))
        except (ModelError, DesignError):
            pass
    if multistart > 0:
        unit = qmc.LatinHypercube(d=len(keys), seed=seed).random(multistart)
        out += [("hypercube", log_lo + u * (log_hi - log_lo)) for u in unit]
    return out


def _dips(frf: FRFRecord) -> NDArray[np.float64]:
    """Antiresonances of a measured FRF: minima of log10 |H| with half a decade of
    prominence, away (0.05 decade) from the band's ends, Hz."""
    f = frf.frequency_hz
    dips, _ = find_peaks(-np.log10(np.abs(frf.response)), prominence=0.5)
    edge = 10**0.05
    return f[dips[(f[dips] > f[0] * edge) & (f[dips] < f[-1] / edge)]]


def _alternatives(converged: list[tuple[str, Any]], keys: Sequence[str]
                  ) -> tuple[tuple[tuple[float, ...], float], ...]:
    """Other local minima that fit nearly as well (cost within :data:`ALTERNATIVE_COST`
    of the best) at values more than 2 % away: the data cannot tell them from the best."""
    best = converged[0][1]
    found: list[Any] = [best]
    for _, r in converged[1:]:
        if r.cost > ALTERNATIVE_COST * best.cost:
            continue
        if all(np.max(np.abs(r.x - f.x)) > math.log(1.02) for f in found):
            found.append(r)
    return tuple((tuple(float(v) for v in np.exp(r.x)), float(r.cost / best.cost))
                 for r in found[1:])
