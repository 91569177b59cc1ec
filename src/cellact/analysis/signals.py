"""Drive voltages for time simulation: step, sine, chirp, and sampled signals."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cellact.errors import ModelError

__all__ = ["Signal", "step", "sine", "chirp", "sampled", "EXPERIMENT_CHIRP"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Signal:
    """A voltage V(t) (vectorised) with its highest frequency (for the step size)."""

    name: str
    voltage: Callable[[Any], Any]
    max_frequency: float
    description: str


def step(amplitude: float, delay: float = 0.0) -> Signal:
    """V = amplitude for t >= delay, else 0."""
    return Signal("step", lambda t: np.where(np.asarray(t) >= delay, amplitude, 0.0), 0.0,
                  f"step of {amplitude:g} V at {delay:g} s")


def sine(amplitude: float, frequency: float, offset: float = 0.0) -> Signal:
    """V = offset + amplitude sin(2π f t)."""
    if frequency <= 0:
        raise ModelError(f"--frequency {frequency:g} Hz: expected a positive frequency")
    return Signal("sine", lambda t: offset + amplitude * np.sin(2 * math.pi * frequency *
                                                                 np.asarray(t)),
                  frequency, f"sine of {amplitude:g} V at {frequency:g} Hz, offset {offset:g} V")


#: The experiment of Sec. IV-B: 0.3 Hz to 500 Hz, 0 V to 50 V.
EXPERIMENT_CHIRP = {"f_start": 0.3, "f_end": 500.0, "v_min": 0.0, "v_max": 50.0}


def chirp(duration: float, f_start: float = 0.3, f_end: float = 500.0, v_min: float = 0.0,
          v_max: float = 50.0, method: str = "linear") -> Signal:
    """A swept sine between ``v_min`` and ``v_max``, starting at ``v_min`` (Sec. IV-B).

    V = v_min + (v_max - v_min)(1 - cos ψ(t))/2, with ψ the phase of a ``method``
    (linear or logarithmic) sweep from ``f_start`` to ``f_end`` over ``duration``.
    """
    if not 0 < f_start < f_end:
        raise ModelError(f"chirp {f_start:g} Hz to {f_end:g} Hz: expected 0 < start < end")
    if method not in ("linear", "logarithmic"):
        raise ModelError(f"chirp method {method!r}: expected 'linear' or 'logarithmic'")

    ratio = f_end / f_start

    def voltage(t: Array) -> Array:
        if method == "linear":
            psi = 2 * math.pi * (f_start * t + (f_end - f_start) * t * t / (2 * duration))
        else:
            psi = 2 * math.pi * f_start * duration / math.log(ratio) * (
                ratio ** (t / duration) - 1)
        return v_min + (v_max - v_min) * (1 - np.cos(psi)) / 2

    return Signal("chirp", voltage, f_end,
                  f"{method} chirp {f_start:g}-{f_end:g} Hz, {v_min:g}-{v_max:g} V, "
                  f"{duration:g} s")


def sampled(time: Array, voltage: Array, source: str = "samples") -> Signal:
    """A sampled voltage, linearly interpolated; held at its last value after the end."""
    t = np.asarray(time, dtype=float)
    v = np.asarray(voltage, dtype=float)
    if t.ndim != 1 or t.shape != v.shape or len(t) < 2:
        raise ModelError(f"{source}: expected two columns (time, voltage) of equal length, "
                         "at least 2 samples")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise ModelError(f"{source}: holds NaN or infinite samples")
    if np.any(np.diff(t) <= 0):
        raise ModelError(f"{source}: the time column must increase strictly")
    nyquist = 0.5 / float(np.min(np.diff(t)))
    return Signal("sampled", lambda x: np.interp(x, t, v), nyquist,
                  f"sampled signal from {source} ({len(t)} samples)")
