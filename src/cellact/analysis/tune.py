"""Inverse tuning: the free design values that put modes at target frequencies (Sec. V-D).

Least squares on the relative frequency errors (``scipy.optimize.least_squares``, in the
logarithm of each free value, within bounds), with penalties that keep the design inside
its limits: hinge stress below the yield strength at full stroke, and no rhombus driven
flat or square. The sensitivity df/dp at the solution is by central differences.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from cellact.analysis.modes import analyze_modes
from cellact.design.chain import Design
from cellact.design.paths import field_at, with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import DesignError, ModelError
from cellact.statics.performance import analyze_statics
from cellact.units import parse_quantity

__all__ = ["Target", "TuneResult", "parse_target", "tune"]

_TARGET = re.compile(r"^\s*mode\s*(\d+)\s*=\s*(.+)$")


@dataclass(frozen=True)
class Target:
    """Mode ``mode`` (1 = lowest) at ``frequency_hz``."""

    mode: int
    frequency_hz: float


@dataclass(frozen=True)
class TuneResult:
    """The tuned design and how it was reached.

    ``sensitivity[i][j]`` is d f_i / d p_j (Hz per SI unit of free value j).
    """

    design: Design
    free: tuple[str, ...]
    initial: tuple[float, ...]
    values: tuple[float, ...]
    bounds: tuple[tuple[float, float], ...]
    targets: tuple[Target, ...]
    achieved_hz: tuple[float, ...]
    sensitivity: tuple[tuple[float, ...], ...]
    evaluations: int
    warnings: tuple[str, ...]


def parse_target(text: str) -> Target:
    """``mode1=30 Hz`` (or ``mode2 = 200``, Hz assumed)."""
    m = _TARGET.match(text)
    if not m:
        raise DesignError(f"--target {text!r}: expected modeK=FREQUENCY, e.g. \"mode1=30 Hz\"")
    raw = m.group(2).strip()
    try:
        value = float(raw)
    except ValueError:
        value = parse_quantity(raw, "frequency", f"--target {text}")
    mode = int(m.group(1))
    if mode < 1 or value <= 0:
        raise DesignError(f"--target {text!r}: expected a mode from 1 and a positive frequency")
    return Target(mode, value)


def _frequencies(design: Design, formulation: str, count: int) -> NDArray[np.float64]:
    model = linearize(design, formulation)
    if count > model.ndof:
        raise ModelError(f"mode{count}: the design has only {model.ndof} modes")
    return analyze_modes(model, lowest=count).natural_frequencies_hz


def _limits(design: Design) -> list[str]:
    return [w for w in analyze_statics(design).warnings
            if "yield strength" in w or "flat" in w or "square" in w]


def tune(design: Design, targets: Sequence[Target], free: Sequence[str],
         bounds: Mapping[str, tuple[float, float]] | None = None,
         formulation: str = "derived", tolerance: float = 1e-3) -> TuneResult:
    """Solve for ``free`` values (SI) that put the modes at their ``targets``.

    Default bounds are a tenth and ten times each starting value.

    Raises
    ------
    ModelError
        When no values within the bounds meet the targets to ``tolerance`` (relative),
        naming the best frequencies reached, or when the solution breaks a limit.
    """
    if not targets:
        raise DesignError("tune: give at least one --target")
    if not free:
        raise DesignError("tune: give at least one --free value to vary")
    bounds = dict(bounds or {})
    for key in bounds:
        if key not in free:
            raise DesignError(f"--bounds {key}: not one of the --free values")
    x0, lo, hi = [], [], []
    for key in free:
        value, spec = field_at(design, key)
        if spec.role not in ("quantity", "number") or value is None or value <= 0:
            raise DesignError(f"--free {key}: expected a positive numeric design value")
        b = bounds.get(key, (value / 10, value * 10))
        if not 0 < b[0] < b[1]:
            raise DesignError(f"--bounds {key}: expected 0 < low < high")
        x0.append(float(value))
        lo.append(b[0])
        hi.append(b[1])
    count = max(t.mode for t in targets)
    goal = np.array([t.frequency_hz for t in targets])
    index = np.array([t.mode - 1 for t in targets])

    def build(logx: NDArray[np.float64]) -> Design:
        return with_values(design, dict(zip(free, np.exp(logx), strict=True)))

    def residuals(logx: NDArray[np.float64]) -> NDArray[np.float64]:
        d = build(logx)
        f = _frequencies(d, formulation, count)[index]
        penalty = 10.0 * len(_limits(d))
        return np.concatenate((f / goal - 1, [penalty]))

    start = np.log(np.clip(x0, lo, hi))
    sol = least_squares(residuals, start, bounds=(np.log(lo), np.log(hi)), x_scale=1.0,
                        diff_step=1e-6, xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)
    tuned = build(sol.x)
    achieved = _frequencies(tuned, formulation, count)[index]
    if np.max(np.abs(achieved / goal - 1)) > tolerance:
        best = ", ".join(f"mode{t.mode} = {f:.4g} Hz" for t, f in zip(targets, achieved,
                                                                      strict=True))
        want = ", ".join(f"mode{t.mode} = {t.frequency_hz:.4g} Hz" for t in targets)
        raise ModelError(f"cannot reach {want} by varying {', '.join(free)} within their "
                         f"bounds; the closest is {best}")
    broken = _limits(tuned)
    if broken:
        raise ModelError(f"the values that reach the targets break a limit: {broken[0]}")
    values = np.exp(sol.x)
    sens = []
    for j in range(len(free)):
        step = 1e-4 * values[j]
        up = _frequencies(with_values(tuned, {free[j]: values[j] + step}), formulation,
                          count)[index]
        down = _frequencies(with_values(tuned, {free[j]: values[j] - step}), formulation,
                            count)[index]
        sens.append((up - down) / (2 * step))
    sensitivity = tuple(tuple(float(s[i]) for s in sens) for i in range(len(targets)))
    return TuneResult(
        design=tuned, free=tuple(free), initial=tuple(x0), values=tuple(map(float, values)),
        bounds=tuple(zip(lo, hi, strict=True)), targets=tuple(targets),
        achieved_hz=tuple(map(float, achieved)), sensitivity=sensitivity,
        evaluations=int(sol.nfev), warnings=tuple(analyze_statics(tuned).warnings),
    )


