"""Measured records in SI, checked where they are made."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cellact.errors import DataError

__all__ = ["TimeRecord", "FRFRecord", "check_time_record"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class TimeRecord:
    """Sampled input (V) and output (m) on one even time base (s)."""

    time: Array
    input: Array
    output: Array
    source: str
    input_name: str = "input"
    output_name: str = "output"

    @property
    def sample_rate(self) -> float:
        """Samples per second."""
        return (len(self.time) - 1) / (self.time[-1] - self.time[0])

    @property
    def duration(self) -> float:
        """Length of the record, s."""
        return float(self.time[-1] - self.time[0])


@dataclass(frozen=True)
class FRFRecord:
    """A frequency response output/input (SI: m/V), with its coherence when estimated."""

    frequency_hz: Array
    response: NDArray[np.complex128]
    source: str
    coherence: Array | None = None
    estimator: str = ""
    unit: str = "m/V"


def _clipped(x: Array) -> bool:
    """Flat tops at the sensor's range: many samples stuck at the extreme values."""
    span = np.ptp(x)
    if span == 0:
        return False
    for extreme in (np.max(x), np.min(x)):
        at = np.abs(x - extreme) <= 1e-9 * span
        if np.count_nonzero(at) < max(5, len(x) // 200):
            continue
        runs = np.diff(np.flatnonzero(np.diff(np.concatenate(([0], at.astype(int), [0])))))[::2]
        if runs.size and np.max(runs) >= 5:
            return True
    return False


def check_time_record(time: Array, channels: dict[str, Array], source: str) -> None:
    """Raise :class:`DataError` for NaN, uneven or decreasing time, unequal lengths, clipping."""
    lengths = {name: len(v) for name, v in channels.items()} | {"time": len(time)}
    if len(set(lengths.values())) != 1:
        raise DataError(f"{source}: channels of different lengths "
                        f"({', '.join(f'{k} {v}' for k, v in lengths.items())})")
    if len(time) < 16:
        raise DataError(f"{source}: {len(time)} samples; expected at least 16")
    for name, values in {"time": time, **channels}.items():
        bad = ~np.isfinite(values)
        if np.any(bad):
            raise DataError(f"{source}: {name} has {int(np.count_nonzero(bad))} NaN or "
                            f"infinite sample(s), the first at sample {int(np.argmax(bad))}")
    dt = np.diff(time)
    if np.any(dt <= 0):
        raise DataError(f"{source}: time is not increasing at sample {int(np.argmax(dt <= 0)) + 1}")
    if np.max(np.abs(dt - np.median(dt))) > 0.01 * np.median(dt):
        raise DataError(f"{source}: uneven time steps ({np.min(dt):.4g} s to {np.max(dt):.4g} s); "
                        "expected a constant sample rate")
    for name, values in channels.items():
        if _clipped(values):
            raise DataError(f"{source}: {name} is clipped (flat tops at "
                            f"{np.min(values):.6g} / {np.max(values):.6g}): the sensor's range "
                            "was exceeded")
