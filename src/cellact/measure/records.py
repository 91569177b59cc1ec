"""Measured records in SI, checked where they are made."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cellact.errors import DataError

__all__ = ["TimeRecord", "FRFRecord", "check_time_record", "FEW_AVERAGES"]

#: Below this many Welch averages the coherence is close to 1 whatever the noise: a warning.
FEW_AVERAGES = 4

Array = NDArray[np.float64]


@dataclass(frozen=True)
class TimeRecord:
    """Sampled input (V) and output (m) on one even time base (s); the names of the columns
    they were read from and the units they were written in (``units``: time, input and
    output unit as read, before conversion to SI)."""

    time: Array
    input: Array
    output: Array
    source: str
    input_name: str = "input"
    output_name: str = "output"
    time_name: str = "time"
    units: tuple[str, str, str] = ("s", "V", "m")

    def provenance(self) -> dict[str, str]:
        """Which file, columns and units the record came from, for a report."""
        return {"file": self.source,
                "time": f"{self.time_name!r}, in {self.units[0]}",
                "input": f"{self.input_name!r}, in {self.units[1]}",
                "output": f"{self.output_name!r}, in {self.units[2]}"}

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
    """A frequency response output/input (SI: m/V), with its coherence when estimated.

    ``averages`` is the number of Welch segments averaged (None for an FRF read from a
    file); ``provenance`` says which file, columns, units and estimation settings made it;
    ``segments`` holds each Welch segment's spectra X and Y on the FRF's lines, (averages,
    lines) each, for a bootstrap over segments (None for an FRF read from a file);
    ``estimate`` how it was estimated (a :class:`cellact.measure.frf.WelchEstimate`), so that
    a fit can pass its model through the same estimate (None for an FRF read from a file).
    """

    frequency_hz: Array
    response: NDArray[np.complex128]
    source: str
    coherence: Array | None = None
    estimator: str = ""
    unit: str = "m/V"
    averages: int | None = None
    provenance: Mapping[str, str] = field(default_factory=dict)
    segments: tuple[NDArray[np.complex128], NDArray[np.complex128]] | None = field(
        default=None, repr=False)
    estimate: Any = field(default=None, repr=False)

    @property
    def warnings(self) -> tuple[str, ...]:
        """What a reader of this estimate should know (too few averages)."""
        if self.averages is not None and self.averages < FEW_AVERAGES:
            return (f"{self.source}: the FRF averages {self.averages} Welch segment(s), fewer "
                    f"than {FEW_AVERAGES}: its coherence is close to 1 whatever the noise; "
                    "use a longer record, a shorter --segment or a higher --fmin",)
        return ()


def _clipped(x: Array) -> bool:
    """Flat tops at the sensor's range: runs of 5 or more samples stuck at an extreme value,
    inside the record. A run that starts or ends the record is the rest before or after the
    drive (a chirp from 0 V after 2 s at 0 V), not clipping."""
    span = np.ptp(x)
    if span == 0:
        return False
    for extreme in (np.max(x), np.min(x)):
        at = np.abs(x - extreme) <= 1e-9 * span
        if np.count_nonzero(at) < max(5, len(x) // 200):
            continue
        edges = np.flatnonzero(np.diff(np.concatenate(([0], at.astype(int), [0]))))
        starts, ends = edges[::2], edges[1::2]  # each run is x[start:end]
        inside = (starts > 0) & (ends < len(x))
        if np.any((ends - starts)[inside] >= 5):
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
