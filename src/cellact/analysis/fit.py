"""Fitting the physical model to a measured frequency response (Sec. IV-B).

Weighted least squares (``scipy.optimize.least_squares``) on the logarithm of each free
parameter, within bounds, of either the complex response relative to its magnitude,
r = w (H_model - H_meas)/|H_meas|, or the log magnitude and phase. The default weight is the
paper's: 1 within half a decade above and below each resonant peak of the measurement, 0
elsewhere; user bands and coherence weighting (w ← w γ²) are options. Confidence
intervals come from the Jacobian at the solution: cov = s² (JᵀJ)⁻¹ with
s² = SSR / (m - p), 95 % from Student's t, mapped back from the logarithms.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares
from scipy.signal import find_peaks
from scipy.stats import t as student_t

from cellact.analysis.frequency import frequency_response
from cellact.analysis.modes import analyze_modes
from cellact.design.chain import Design
from cellact.design.paths import field_at, with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import DesignError, ModelError
from cellact.measure.records import FRFRecord

__all__ = ["FitResult", "fit_model", "peak_weights", "resolve_parameter"]

_SHORT = ("k_x", "k_y", "suspended_mass", "theta0", "oblique_link_mass", "side_link_mass",
          "output_link_mass", "oblique_link_inertia")


@dataclass(frozen=True)
class FitResult:
    """Fitted values with 95 % intervals, their correlation, and the fit's quality."""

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


def resolve_parameter(design: Design, name: str) -> str:
    """A full key path: short names (``k_x``) mean the outermost layer's."""
    key = name.strip()
    if key in _SHORT:
        key = f"layer{design.depth}.{key}"
    elif key in ("damping_ratio", "zeta"):
        key = "damping.ratio"
    elif key in ("force_per_volt", "f0"):
        key = "drive.force_per_volt"
    value, spec = field_at(design, key)
    if spec.role not in ("quantity", "number"):
        raise DesignError(f"--fit {name}: expected a numeric design value")
    return key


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


def fit_model(design: Design, frf: FRFRecord, parameters: Sequence[str],
              bounds: Mapping[str, tuple[float, float]] | None = None,
              bands: Sequence[tuple[float, float]] | None = None, use_coherence: bool = False,
              objective: str = "complex", formulation: str = "derived",
              input: str = "voltage", output: str = "output") -> FitResult:
    """Fit ``parameters`` of ``design`` to a measured FRF (output/input, SI).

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
    if len(set(keys)) != len(keys):
        raise DesignError("fit: a parameter is named twice")
    f, h_meas = frf.frequency_hz, frf.response
    if bands:
        w = np.zeros_like(f)
        for band_lo, band_hi in bands:
            w[(f >= band_lo) & (f <= band_hi)] = 1.0
        _, peaks = peak_weights(f, h_meas)
    else:
        w, peaks = peak_weights(f, h_meas)
    if use_coherence and frf.coherence is not None:
        w = w * frf.coherence
    if np.count_nonzero(w) <= len(keys):
        raise ModelError("fit: too few weighted frequencies for the parameters")
    x0, lo, hi = [], [], []
    bounds = dict(bounds or {})
    for key in keys:
        value, _ = field_at(design, key)
        if value is None or value <= 0:
            raise DesignError(f"--fit {key}: needs a positive starting value in the design")
        b = bounds.get(key, (value / 20, value * 20))
        x0.append(float(value))
        lo.append(b[0])
        hi.append(b[1])
    sw = np.sqrt(w)
    scale = np.abs(h_meas)

    def model(logx: NDArray[np.float64]) -> NDArray[np.complex128]:
        d = with_values(design, dict(zip(keys, np.exp(logx), strict=True)))
        return frequency_response(linearize(d, formulation), f, input, output,
                                  markers=False).response[0]

    def residuals(logx: NDArray[np.float64]) -> NDArray[np.float64]:
        h = model(logx)
        if objective == "complex":
            r = sw * (h - h_meas) / scale
            return np.concatenate((r.real, r.imag))
        with np.errstate(divide="ignore"):
            dmag = np.log(np.abs(h)) - np.log(np.abs(h_meas))
        dph = np.angle(h / h_meas)
        return np.concatenate((sw * dmag, sw * dph))

    start = np.log(np.clip(x0, lo, hi))
    sol = least_squares(residuals, start, bounds=(np.log(lo), np.log(hi)), x_scale=1.0,
                        diff_step=1e-6, xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=300)
    if sol.status <= 0:
        raise ModelError(f"fit did not converge: {sol.message}")
    p = len(keys)
    jtj = sol.jac.T @ sol.jac
    if np.linalg.cond(jtj) > 1e12:
        raise ModelError(f"fit: {', '.join(keys)} cannot be told apart by these data (the "
                         "Jacobian is singular); fit fewer parameters or weight other bands")
    dof = int(max(int(np.count_nonzero(np.concatenate((sw, sw)))) - p, 1))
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
    return FitResult(
        design=fitted, names=tuple(keys), initial=tuple(x0), values=tuple(map(float, values)),
        ci95=ci, correlation=corr, residual_rms=float(np.sqrt(s2)), weights=w,
        natural_frequencies_before_hz=analyze_modes(linearize(design, formulation))
        .natural_frequencies_hz,
        natural_frequencies_after_hz=analyze_modes(linearize(fitted, formulation))
        .natural_frequencies_hz,
        measured_peaks_hz=peaks, model_response=model(sol.x), evaluations=int(sol.nfev),
        seconds=time.perf_counter() - started,
    )
