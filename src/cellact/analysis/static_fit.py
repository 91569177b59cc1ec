r"""Static identification: design values that reproduce a measured stroke and blocked force.

The measurements :math:`y_i \pm \sigma_i` (1σ) are the chain's free displacement
(``stroke``, the compliant large-stroke prediction), its ``blocked_force`` and its output
``stiffness`` at a drive voltage. The fitted values :math:`p` (any numeric design values,
e.g. the first layer's ``blocked_force`` and ``free_displacement``, which the shipped files
assume) minimise

.. math:: \sum_i \Big(\frac{\ln m_i(p) - \ln y_i}{\sigma_i / y_i}\Big)^2

in the logarithm of each value, within bounds (``scipy.optimize.least_squares``). Their
covariance is :math:`(J^T J)^{-1}` of the residuals above, which carry the measurement
uncertainties: with as many measurements as values the fit is exact and the interval is
the uncertainty propagated through the model; with more, it is scaled by nothing (the
stated uncertainties are taken as known), and the reduced :math:`\chi^2` says whether they
were.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from cellact.analysis.tune import starts_and_bounds
from cellact.design.chain import Design
from cellact.design.paths import resolve_parameter, with_values
from cellact.errors import DesignError, ModelError
from cellact.statics.performance import analyze_statics

__all__ = ["MEASURABLES", "StaticMeasurement", "StaticFitResult", "fit_statics"]

#: What can be measured, with the statics figure it is compared with.
MEASURABLES = {"stroke": "free displacement (compliant, large stroke)",
               "blocked_force": "blocked force", "stiffness": "output stiffness"}


@dataclass(frozen=True)
class StaticMeasurement:
    """A measured ``quantity`` (a key of :data:`MEASURABLES`): value and 1σ, SI."""

    quantity: str
    value: float
    sigma: float

    def __post_init__(self) -> None:
        if self.quantity not in MEASURABLES:
            raise DesignError(f"measurement {self.quantity!r}: expected one of "
                              f"{', '.join(MEASURABLES)}")
        if not (math.isfinite(self.value) and self.value > 0):
            raise DesignError(f"--{self.quantity.replace('_', '-')} {self.value!r}: expected "
                              "a positive, finite measurement")
        if not (math.isfinite(self.sigma) and 0 < self.sigma < self.value):
            raise DesignError(f"uncertainty of {self.quantity} {self.sigma!r}: expected a "
                              "positive value below the measurement")


@dataclass(frozen=True)
class StaticFitResult:
    """Fitted values with 95 % intervals, and the predictions before and after (SI)."""

    design: Design
    names: tuple[str, ...]
    initial: tuple[float, ...]
    values: tuple[float, ...]
    ci95: tuple[tuple[float, float], ...]
    measurements: tuple[StaticMeasurement, ...]
    before: tuple[float, ...]
    after: tuple[float, ...]
    chi2_reduced: float | None


def _predict(design: Design, voltage: float | None, quantities: Sequence[str]) -> np.ndarray:
    r = analyze_statics(design, voltage)
    figures = {"stroke": r.free_displacement.compliant, "blocked_force": r.blocked_force,
               "stiffness": r.stiffness}
    return np.array([abs(float(figures[q])) for q in quantities])


def fit_statics(design: Design, measurements: Sequence[StaticMeasurement],
                parameters: Sequence[str], voltage: float | None = None,
                bounds: Mapping[str, tuple[float, float]] | None = None) -> StaticFitResult:
    """Fit ``parameters`` so that the statics at ``voltage`` (default: the stack's maximum)
    reproduce ``measurements`` (module docstring).

    Raises
    ------
    DesignError
        For no parameters, more parameters than measurements, a quantity measured twice.
    ModelError
        When the fit does not converge, ends on a bound, or the measurements cannot
        identify the values (a singular Jacobian).
    """
    if not parameters:
        raise DesignError("fit-statics: give at least one value to fit (--fit ...)")
    names = [m.quantity for m in measurements]
    if len(set(names)) != len(names):
        raise DesignError("fit-statics: a quantity is measured twice")
    if len(parameters) > len(measurements):
        raise DesignError(f"fit-statics: {len(parameters)} values from {len(measurements)} "
                          "measurement(s); give at least as many measurements as values")
    keys = [resolve_parameter(design, p) for p in parameters]
    if len(set(keys)) != len(keys):
        raise DesignError("fit-statics: a value is named twice")
    x0, lo, hi = starts_and_bounds(design, keys, bounds, 100.0, "--fit")
    y = np.array([m.value for m in measurements])
    rel = np.array([m.sigma / m.value for m in measurements])

    def build(logx: np.ndarray) -> Design:
        return with_values(design, dict(zip(keys, np.exp(logx), strict=True)))

    def residuals(logx: np.ndarray) -> np.ndarray:
        return (np.log(_predict(build(logx), voltage, names)) - np.log(y)) / rel

    sol: Any = least_squares(residuals, np.log(np.clip(x0, lo, hi)),
                             bounds=(np.log(lo), np.log(hi)), diff_step=1e-7, xtol=1e-12,
                             ftol=1e-12, gtol=1e-12, max_nfev=400)
    if sol.status <= 0:
        raise ModelError(f"fit-statics did not converge: {sol.message}")
    at_bound = [k for k, x, a, b in zip(keys, sol.x, np.log(lo), np.log(hi), strict=True)
                if min(x - a, b - x) < 1e-6]
    if at_bound:
        raise ModelError(f"fit-statics: {', '.join(at_bound)} ended on a bound; the "
                         "measurements cannot be reached by these values")
    jtj = sol.jac.T @ sol.jac
    if np.linalg.cond(jtj) > 1e12:
        raise ModelError(f"fit-statics: {', '.join(keys)} cannot be told apart by these "
                         "measurements; fit fewer values or measure more")
    sd = np.sqrt(np.diag(np.linalg.inv(jtj)))
    if np.any(1.96 * sd > math.log(10)):
        worst = keys[int(np.argmax(sd))]
        raise ModelError(f"fit-statics: {worst} is not identifiable from these measurements "
                         "(its 95 % interval spans more than a factor of 10)")
    ci = tuple((float(math.exp(x - 1.96 * s)), float(math.exp(x + 1.96 * s)))
               for x, s in zip(sol.x, sd, strict=True))
    fitted = build(sol.x)
    dof = len(measurements) - len(keys)
    return StaticFitResult(
        design=fitted, names=tuple(keys), initial=tuple(x0),
        values=tuple(float(v) for v in np.exp(sol.x)), ci95=ci,
        measurements=tuple(measurements),
        before=tuple(map(float, _predict(design, voltage, names))),
        after=tuple(map(float, _predict(fitted, voltage, names))),
        chi2_reduced=float(2 * sol.cost / dof) if dof > 0 else None,
    )
