r"""Identifying a stack's Prandtl–Ishlinskii hysteresis from a measured quasi-static loop,
and synthetic loops of a given hysteresis fraction (``docs/hysteresis.md``, "The fit").

The PI output is linear in its weights (eq. H2): with the thresholds fixed, the model of
the measured displacement d_k is d_k ≈ c + Σ_i w_i F_{r_i}[V]_k, a linear least-squares
problem in (c, w), solved with bounds c free, w_i ≥ 0 (Kuhnen 2003: nonnegative weights
make the model monotone and invertible once w_0 > 0, eq. H5). The offset c absorbs the
sensor's zero. The operators start at rest at zero before the first sample (eq. H3), so
the record should begin at the demagnetised state, or at 0 V after the stack has rested.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import lsq_linear

from cellact.design.hysteresis import StackHysteresis
from cellact.dynamics.hysteresis import PIOperator, loop_width
from cellact.errors import DataError, ModelError

__all__ = ["HysteresisFit", "fit_hysteresis", "hysteresis_fraction", "measured_fraction",
           "fit_thresholds", "synthetic_hysteresis", "synthetic_loop", "MIN_SAMPLES"]

Array = NDArray[np.float64]

#: Fewest samples a loop is fitted from.
MIN_SAMPLES = 16


@dataclass(frozen=True)
class HysteresisFit:
    """A PI model fitted to a loop.

    Attributes
    ----------
    hysteresis : StackHysteresis
        The thresholds (V) and weights (m/V); no creep (a quasi-static loop has none).
    offset : float
        The displacement's zero offset c, m.
    fitted : ndarray, (n,)
        c + PI[V] on the samples, m.
    residual_rms : float
        RMS of the data minus ``fitted``, m.
    stroke : float
        Range of the measured displacement, m.
    fraction : float
        The fitted model's hysteresis fraction over the data's voltage range (eq. H12).
    measured_fraction : float
        The same read from the data's last rising and falling branches (NaN without both);
        noise widens it.
    """

    hysteresis: StackHysteresis
    offset: float
    fitted: Array
    residual_rms: float
    stroke: float
    fraction: float
    measured_fraction: float

    @property
    def relative_residual(self) -> float:
        """residual_rms over the stroke."""
        return self.residual_rms / self.stroke if self.stroke > 0 else math.inf


def fit_thresholds(voltage: ArrayLike, count: int) -> Array:
    """``count`` thresholds r_i = i R / count, i = 0..count−1, with R half the voltage range.

    R = (max V − min V)/2 is max|V| for a loop symmetric about 0 V (Kuhnen's choice) and
    V_max/2 for a one-sided loop 0..V_max: an operator of r ≥ R never moves within the
    periodic loop and would be identified from the initial loading curve alone.
    """
    v = np.asarray(voltage, dtype=float)
    if count < 1:
        raise DataError(f"--thresholds {count}: expected at least 1")
    span = 0.5 * float(np.max(v) - np.min(v))
    if not span > 0:
        raise DataError("the voltage does not change: a loop needs a voltage sweep")
    return span * np.arange(count) / count


def fit_hysteresis(voltage: ArrayLike, displacement: ArrayLike, thresholds: int = 8,
                   source: str = "data") -> HysteresisFit:
    """Fit thresholds and weights to a loop (eq. H14).

    Parameters
    ----------
    voltage, displacement : array_like, (n,)
        The samples, V and m, in time order; the stack's free displacement.
    thresholds : int
        Number of play operators, on :func:`fit_thresholds`.
    source : str
        Named in errors.

    Raises
    ------
    DataError
        Too few or non-finite samples, no voltage sweep, or no rise of displacement with
        voltage (w_0 = 0: not invertible).
    """
    v = np.asarray(voltage, dtype=float).ravel()
    d = np.asarray(displacement, dtype=float).ravel()
    if v.shape != d.shape:
        raise DataError(f"{source}: {len(v)} voltages and {len(d)} displacements; expected "
                        "one of each per sample")
    if len(v) < MIN_SAMPLES:
        raise DataError(f"{source}: {len(v)} sample{'' if len(v) == 1 else 's'}; expected at "
                        f"least {MIN_SAMPLES}")
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(d))):
        k = int(np.argmax(~(np.isfinite(v) & np.isfinite(d))))
        raise DataError(f"{source}: sample {k + 1} is not a finite number")
    r = fit_thresholds(v, thresholds)
    level = float(np.max(np.abs(d)))
    if not float(np.max(d) - np.min(d)) > 1e-9 * level or level < 1e-300:
        raise DataError(f"{source}: the displacement does not change (it stays at "
                        f"{float(d[0]) * 1e6:.6g} um); expected a loop of a stack's "
                        "displacement against its voltage")
    z = PIOperator(r, np.ones_like(r)).states(v)                     # (n, m)
    basis = np.hstack((np.ones((len(v), 1)), z))                      # (n, 1 + m)
    scale = np.max(np.abs(basis), axis=0)
    scale[scale == 0] = 1.0
    d_scale = float(np.max(np.abs(d - np.mean(d)))) or 1.0
    lower = np.r_[-np.inf, np.zeros(len(r))]
    # The bounded problem on the (1 + m) x (1 + m) triangle of a QR factorisation: the same
    # minimiser (||Ax - b||² = ||Rx - Qᵀb||² + a constant), in time linear in the samples.
    q, tri = np.linalg.qr(basis / scale)
    sol = lsq_linear(tri, q.T @ (d / d_scale), bounds=(lower, np.full(len(r) + 1, np.inf)),
                     method="bvls", tol=1e-12)
    coef = sol.x / scale * d_scale
    offset, w = float(coef[0]), coef[1:]
    if not w[0] > 1e-9 * float(np.sum(w)) or not np.sum(w) > 0:
        raise DataError(f"{source}: the fitted linear weight w_0 is zero: the displacement "
                        "does not rise with the voltage on every branch; expected a loop "
                        "of a stack's displacement against its voltage")
    fitted = offset + basis[:, 1:] @ w
    stroke = float(np.max(d) - np.min(d))
    h = StackHysteresis(thresholds=tuple(float(x) for x in r),
                        weights=tuple(float(x) for x in w))
    return HysteresisFit(h, offset, fitted, float(np.sqrt(np.mean((d - fitted) ** 2))),
                         stroke, hysteresis_fraction(h, float(np.min(v)), float(np.max(v))),
                         measured_fraction(v, d))


def hysteresis_fraction(hysteresis: StackHysteresis | PIOperator, v_min: float,
                        v_max: float) -> float:
    """Largest loop width over the stroke of the periodic loop v_min..v_max (eq. H12)."""
    op = hysteresis if isinstance(hysteresis, PIOperator) else \
        PIOperator.from_hysteresis(hysteresis)
    width, stroke = loop_width(op, v_min, v_max)
    return width / stroke if stroke > 0 else math.nan


def measured_fraction(voltage: ArrayLike, displacement: ArrayLike, points: int = 201) -> float:
    """The largest width of the last rising and last falling branches of a loop over its
    stroke, read from the samples (NaN without both branches)."""
    v = np.asarray(voltage, dtype=float)
    d = np.asarray(displacement, dtype=float)
    dv = np.diff(v)
    sign = np.sign(dv)
    branches: dict[float, tuple[int, int]] = {}
    k = 0
    while k < len(sign):
        if sign[k] == 0:
            k += 1
            continue
        j = k
        while j + 1 < len(sign) and sign[j + 1] in (sign[k], 0):
            j += 1
        branches[float(sign[k])] = (k, j + 1)  # the last one of each direction
        k = j + 1
    if 1.0 not in branches or -1.0 not in branches:
        return math.nan
    (a0, a1), (b0, b1) = branches[1.0], branches[-1.0]
    va, da = v[a0:a1 + 1], d[a0:a1 + 1]
    vb, db = v[b0:b1 + 1][::-1], d[b0:b1 + 1][::-1]
    lo, hi = max(va[0], vb[0]), min(va[-1], vb[-1])
    if not hi > lo:
        return math.nan
    grid = np.linspace(lo, hi, points)
    width = np.interp(grid, vb, db) - np.interp(grid, va, da)
    stroke = float(max(da.max(), db.max()) - min(da.min(), db.min()))
    return float(np.max(np.abs(width)) / stroke) if stroke > 0 else math.nan


def synthetic_hysteresis(free_displacement: float, max_voltage: float, fraction: float = 0.12,
                         thresholds: int = 8, creep: float = 0.0,
                         creep_time: float = 0.1) -> StackHysteresis:
    r"""A PI model whose periodic loop 0..V_max has the given hysteresis fraction (eq. H15).

    Thresholds r_i = i A/n, A = V_max/2; weights w_0 = a, w_i = b (i ≥ 1). With positive
    weights every operator's width is largest at mid-range, so the loop's is (eq. H12):

    .. math:: \frac{2b\sum_i \min(r_i, A - r_i)}{2aA + 2b\sum_i (A - r_i)} = h,

    which fixes a/b; the scale makes the initial loading curve reach ``free_displacement``
    at V_max, Σ w_i (V_max − r_i) = β V_max, the datasheet's free stroke.
    """
    n = int(thresholds)
    if n < 2:
        raise ModelError(f"thresholds {n}: a synthetic loop needs at least 2")
    if not (free_displacement > 0 and max_voltage > 0):
        raise ModelError("synthetic hysteresis: expected a positive free displacement and "
                         "maximum voltage")
    a_half = 0.5 * max_voltage
    r = a_half * np.arange(n) / n
    s1 = float(np.sum(np.minimum(r[1:], a_half - r[1:])))
    s2 = float(np.sum(a_half - r[1:]))
    if not 0 <= fraction < s1 / s2:
        raise ModelError(f"hysteresis fraction {fraction:g}: expected 0 to {s1 / s2:.3g} "
                         f"with {n} thresholds")
    w = np.ones(n)
    w[0] = (s1 - fraction * s2) / (fraction * a_half) if fraction > 0 else 1.0
    if fraction == 0:
        w[1:] = 0.0
    w *= free_displacement / float(np.sum(w * (max_voltage - r)))
    return StackHysteresis(thresholds=tuple(float(x) for x in r),
                           weights=tuple(float(x) for x in w), creep=creep,
                           creep_time=creep_time)


def synthetic_loop(hysteresis: StackHysteresis, max_voltage: float, cycles: int = 2,
                   points: int = 200, noise: float = 0.0,
                   seed: int = 0) -> tuple[Array, Array]:
    """(V, displacement) of a quasi-static triangular sweep 0 → V_max → 0, ``cycles`` times
    from the demagnetised state, ``points`` samples a half cycle, with white noise of
    ``noise`` times the free displacement at V_max (seeded)."""
    half = np.linspace(0.0, max_voltage, points + 1)
    v = np.concatenate([np.zeros(1)] + [np.concatenate((half[1:], half[::-1][1:]))
                                        for _ in range(cycles)])
    y = PIOperator.from_hysteresis(hysteresis)(v)
    if noise:
        y = y + np.random.default_rng(seed).normal(0.0, noise * float(np.max(y)), len(y))
    return v, y
