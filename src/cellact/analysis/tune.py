"""Inverse tuning: the free design values that put modes at target frequencies (Sec. V-D).

Least squares on the relative frequency errors (``scipy.optimize.least_squares``, in the
logarithm of each free value, within bounds), with penalties that keep the design inside
its limits: hinge stress below the yield strength at full stroke, and no rhombus driven
flat or square. The sensitivity df/dp at the solution is by central differences.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from cellact.analysis.modes import analyze_modes
from cellact.design.chain import Design
from cellact.design.paths import field_at, with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import DesignError, ModelError
from cellact.statics.lumped import value_in_use
from cellact.statics.performance import analyze_statics
from cellact.units import parse_number, parse_quantity

__all__ = ["Target", "TuneResult", "parse_target", "tune", "match_frequencies",
           "starts_and_bounds"]

_TARGET = re.compile(r"^\s*(mode|zero)\s*(\d+)\s*=\s*(.+)$")


@dataclass(frozen=True)
class Target:
    """Mode ``mode`` (1 = lowest) at ``frequency_hz``; with ``kind="zero"``, the ``mode``-th
    zero of the output's response to the voltage (an antiresonance)."""

    mode: int
    frequency_hz: float
    kind: str = "mode"

    @property
    def label(self) -> str:
        return f"{self.kind}{self.mode}"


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
    """``mode1=30 Hz``, ``zero1=80 Hz`` (or ``mode2 = 200``, Hz assumed)."""
    m = _TARGET.match(text)
    if not m:
        raise DesignError(f"--target {text!r}: expected modeK=FREQUENCY or zeroK=FREQUENCY, "
                          "e.g. \"mode1=30 Hz\"")
    raw = m.group(3).strip()
    try:
        value = parse_number(raw, f"--target {text}")  # a bare number is in Hz
    except DesignError:
        value = parse_quantity(raw, "frequency", f"--target {text}")
    mode = int(m.group(2))
    if mode < 1 or not value > 0 or not np.isfinite(value):
        raise DesignError(f"--target {text!r}: expected a mode from 1 and a positive, finite "
                          "frequency")
    return Target(mode, value, m.group(1))


def _frequencies(design: Design, formulation: str, targets: Sequence[Target]
                 ) -> NDArray[np.float64]:
    """The design's frequency of each target, Hz (NaN for a zero the model does not have)."""
    model = linearize(design, formulation)
    modes = max((t.mode for t in targets if t.kind == "mode"), default=0)
    if modes > model.ndof:
        raise ModelError(f"mode{modes}: the design has only {model.ndof} modes")
    result = analyze_modes(model, lowest=min(max(t.mode for t in targets), model.ndof))
    out = []
    for t in targets:
        values = result.natural_frequencies_hz if t.kind == "mode" else result.zeros_hz
        out.append(values[t.mode - 1] if t.mode <= len(values) else np.nan)
    return np.array(out, dtype=float)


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
    x0, lo, hi = starts_and_bounds(design, free, bounds, 10.0, "--free")
    goal = np.array([t.frequency_hz for t in targets])
    sol = match_frequencies(design, targets, free, x0, lo, hi, formulation, limits=True)

    def build(logx: NDArray[np.float64]) -> Design:
        return with_values(design, dict(zip(free, np.exp(logx), strict=True)))

    tuned = build(sol.x)
    achieved = _frequencies(tuned, formulation, targets)
    if not np.all(np.abs(achieved / goal - 1) <= tolerance):  # NaN: a zero not reached
        best = ", ".join(f"{t.label} = {f:.4g} Hz" for t, f in zip(targets, achieved,
                                                                   strict=True))
        want = ", ".join(f"{t.label} = {t.frequency_hz:.4g} Hz" for t in targets)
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
                          targets)
        down = _frequencies(with_values(tuned, {free[j]: values[j] - step}), formulation,
                            targets)
        sens.append((up - down) / (2 * step))
    sensitivity = tuple(tuple(float(s[i]) for s in sens) for i in range(len(targets)))
    return TuneResult(
        design=tuned, free=tuple(free), initial=tuple(x0), values=tuple(map(float, values)),
        bounds=tuple(zip(lo, hi, strict=True)), targets=tuple(targets),
        achieved_hz=tuple(map(float, achieved)), sensitivity=sensitivity,
        evaluations=int(sol.nfev), warnings=tuple(analyze_statics(tuned).warnings),
    )




def starts_and_bounds(design: Design, keys: Sequence[str],
                      bounds: Mapping[str, tuple[float, float]] | None, factor: float,
                      option: str) -> tuple[list[float], list[float], list[float]]:
    """The starting value (the one in use, :func:`cellact.statics.lumped.value_in_use`) and
    the bounds of each value an inverse problem solves for: given, or ``factor`` below and
    above the start.

    Raises
    ------
    DesignError
        For a value that is not numeric or not positive, or bounds not 0 < low < high.
    """
    x0, lo, hi = [], [], []
    for key in keys:
        _, spec = field_at(design, key)
        value = value_in_use(design, key)
        if spec.role not in ("quantity", "number") or value is None or value <= 0:
            raise DesignError(f"{option} {key}: needs a positive numeric starting value in "
                              "the design")
        given = (bounds or {}).get(key)
        b = given if given is not None else (_valid(design, key, value, 1 / factor),
                                             _valid(design, key, value, factor))
        if not 0 < b[0] < b[1]:
            raise DesignError(f"--bounds {key}: expected 0 < low < high")
        if given is not None:
            for end in b:
                try:
                    with_values(design, {key: end})
                except DesignError as exc:
                    raise DesignError(f"--bounds {key}: {exc}") from None
        x0.append(float(value))
        lo.append(float(b[0]))
        hi.append(float(b[1]))
    return x0, lo, hi


def _valid(design: Design, key: str, value: float, factor: float) -> float:
    """``value`` x ``factor``, or nearer ``value`` (the factor's square root, repeatedly)
    when the design refuses that value (a damping ratio of 1 or more): a default bound."""
    for _ in range(8):
        try:
            with_values(design, {key: value * factor})
            return value * factor
        except DesignError:
            factor = math.sqrt(factor)
    return value


def match_frequencies(design: Design, targets: Sequence[Target], free: Sequence[str],
                      start: Sequence[float], lower: Sequence[float], upper: Sequence[float],
                      formulation: str = "derived", limits: bool = True) -> Any:
    """The inverse eigenproblem: ``free`` values (SI) whose modes and zeros are ``targets``.

    Least squares on the relative frequency errors in the logarithm of each value, from
    ``start`` within ``lower``..``upper``; with ``limits``, a penalty keeps the design out of
    yield, flat and square. Returns scipy's ``OptimizeResult`` (``x`` the logarithms); a
    target the model lacks (a zero it does not have) counts as a unit error.
    """
    goal = np.array([t.frequency_hz for t in targets])

    def residuals(logx: NDArray[np.float64]) -> NDArray[np.float64]:
        d = with_values(design, dict(zip(free, np.exp(logx), strict=True)))
        r = np.nan_to_num(_frequencies(d, formulation, targets) / goal - 1, nan=1.0)
        penalty = 10.0 * len(_limits(d)) if limits else 0.0
        return np.concatenate((r, [penalty]))

    x0 = np.log(np.clip(start, lower, upper))
    return least_squares(residuals, x0, bounds=(np.log(lower), np.log(upper)), x_scale=1.0,
                         diff_step=1e-6, xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)
