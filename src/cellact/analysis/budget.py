"""Resource estimates: the memory and time a run would take, from its sizes, before it runs.

Pure functions of the sizes (frequencies, samples, coordinates, segments), in SI (bytes,
seconds). The command line compares :attr:`Estimate.memory` with its limit
(``--max-memory``) and refuses, with the estimate in the message, before any work. A sweep
or a sample checks its own sizes (:func:`cellact.analysis.sweep.check_run`).

The constants were measured on a 2-core machine (CPython 3.11, NumPy with OpenBLAS) and
are rounded up: an estimate is meant to be within a factor of about two, and on the safe
side. ``docs/dynamics.md`` describes the solvers they model.

>>> e = frequency_response(100_000_000, ndof=2)
>>> round(e.memory / 2**30, 1), e.what
(32.8, '1e+08 frequencies × 1 output of a 2-coordinate model')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Estimate", "GiB", "DEFAULT_LIMIT", "BATCHED_LIMIT", "frequency_response",
           "time_simulation", "frf_estimate", "dense_matrices", "report", "shown_bytes",
           "shown_seconds"]

#: One gibibyte, bytes.
GiB = 2**30
#: The memory a command may use unless given more (``--max-memory``), bytes.
DEFAULT_LIMIT = 2 * GiB
#: Models up to this many coordinates are solved as one batched dense solve (the same as
#: :data:`cellact.analysis.frequency.BATCHED_LIMIT`).
BATCHED_LIMIT = 64

_F8 = 8  # bytes of a float64
_C16 = 16  # bytes of a complex128
#: Bytes per frequency of the arrays every response keeps (grid, H, |H|, dB, phase, marks).
_PER_FREQUENCY = 160
#: Bytes per line of CSV or JSON text held before it is written.
_PER_TEXT_LINE = 140
#: Seconds per frequency of the batched dense solve, and per cubed coordinate.
_BATCHED_S, _BATCHED_S_N3 = 2e-6, 2e-9
#: Seconds per frequency of one banded LU solve, and per coordinate.
_BANDED_S, _BANDED_S_N = 1e-5, 2e-7
#: Seconds of integration per second simulated per hertz of the fastest drive frequency,
#: and the share added per coordinate (right-hand sides of O(N)).
_SIM_S_PER_HZ, _SIM_PER_DOF = 8e-3, 1 / 200
#: Seconds per sample of CSV text.
_TEXT_S = 1.2e-5


@dataclass(frozen=True)
class Estimate:
    """What a run would take.

    Attributes
    ----------
    what : str
        The sizes, for a message: ``"1e+08 frequencies × 1 output of a 2-coordinate model"``.
    memory : float
        Peak memory, bytes.
    seconds : float
        Wall time on one core, s.
    """

    what: str
    memory: float
    seconds: float

    def __add__(self, other: Estimate) -> Estimate:
        return Estimate(f"{self.what}; {other.what}", max(self.memory, other.memory),
                        self.seconds + other.seconds)


def shown_bytes(n: float) -> str:
    """``2.1 GiB``, ``340 MiB``: a size for a message."""
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def shown_seconds(s: float) -> str:
    """``3 s``, ``4.2 min``, ``17 h``, ``5.1 days``: a duration for a message."""
    if s < 120:
        return f"{s:.2g} s"
    if s < 7200:
        return f"{s / 60:.2g} min"
    if s < 3 * 86400:
        return f"{s / 3600:.2g} h"
    return f"{s / 86400:.2g} days"


def _count(n: float) -> str:
    return f"{n:,.0f}" if n < 1e6 else f"{n:.0e}"


def frequency_response(points: int, ndof: int, outputs: int = 1, text: bool = False
                       ) -> Estimate:
    r"""A frequency response over ``points`` frequencies of a model of ``ndof`` coordinates.

    Up to :data:`BATCHED_LIMIT` coordinates the response is one batched solve of
    :math:`K - \omega^2 M + j\omega C` over every frequency at once: three complex
    ``(points, ndof, ndof)`` arrays (the matrix, LAPACK's copy, a temporary). Beyond, one
    banded solve per frequency (O(ndof) memory, reused).

    Parameters
    ----------
    points : int
        Frequencies.
    ndof : int
        Coordinates of the model (2 per unit of the chain, plus the load's).
    outputs : int
        Output/input pairs computed.
    text : bool
        The response is also printed as CSV or JSON (held as text before it is written).

    Returns
    -------
    Estimate
    """
    per = _PER_FREQUENCY + (_PER_TEXT_LINE if text else 0)
    if ndof <= BATCHED_LIMIT:
        per += 3 * _C16 * ndof**2
        seconds = points * (_BATCHED_S + _BATCHED_S_N3 * ndof**3)
    else:
        seconds = points * (_BANDED_S + _BANDED_S_N * ndof)
    if text:
        seconds += points * _TEXT_S
    what = (f"{_count(points)} frequencies × {outputs} output{'s' if outputs > 1 else ''} "
            f"of a {ndof:,}-coordinate model")
    return Estimate(what, float(points) * outputs * per, seconds * outputs)


def time_simulation(duration: float, sample_rate: float, ndof: int, outputs: int,
                    linear: bool = True, max_frequency: float = 500.0,
                    text: bool = False) -> Estimate:
    r"""A time simulation of ``duration`` seconds sampled at ``sample_rate``.

    Memory: the state history, :math:`2N` values per sample (positions and velocities),
    twice over while the integrator's chunk is copied, once more for the linear run; the
    outputs (nonlinear and linear), time and voltage; the CSV text when written. Time: the
    explicit integrator's steps are bounded by the fastest drive frequency
    (:math:`h \le 0.5 / f_{max}`), each of O(N).

    Parameters
    ----------
    duration, sample_rate : float
        s and Hz.
    ndof : int
        Coordinates N of the model.
    outputs : int
        Output series kept.
    linear : bool
        Whether the linear model runs too.
    max_frequency : float
        The drive's highest frequency, Hz (at least 100 Hz is used, as the integrator does).
    text : bool
        The series are written as CSV.

    Returns
    -------
    Estimate
    """
    samples = math.floor(duration * sample_rate) + 1
    runs = 2 if linear else 1
    per = _F8 * (2 * 2 * ndof * runs + runs * outputs + 2) + (_PER_TEXT_LINE if text else 0)
    seconds = duration * max(max_frequency, 100.0) * _SIM_S_PER_HZ * (1 + ndof * _SIM_PER_DOF)
    seconds *= 1.3 if linear else 1.0
    if text:
        seconds += samples * _TEXT_S
    what = (f"{_count(samples)} samples ({duration:g} s at {sample_rate:g} Hz) × "
            f"{2 * ndof:,} states")
    return Estimate(what, float(samples) * per, seconds)


def frf_estimate(samples: int, segment: int, channels: int = 2) -> Estimate:
    """A Welch estimate of an FRF from a record of ``samples`` per channel with segments
    of ``segment`` samples: the record, the segments' spectra (complex, half length, one
    set per channel pair) and the averaged result.

    Parameters
    ----------
    samples, segment : int
        Record length and Welch segment length, samples.
    channels : int
        Input and output channels.

    Returns
    -------
    Estimate
    """
    segment = max(1, min(segment, samples))
    spectra = 3 * _C16 * (segment // 2 + 1) * 4  # Pxx, Pyy, Pxy with scipy's temporaries
    memory = float(samples) * channels * _F8 * 3 + spectra
    seconds = samples * channels * 1e-7 * max(1.0, math.log2(segment))
    return Estimate(f"a record of {_count(samples)} samples in segments of {_count(segment)}",
                    memory, seconds)


def dense_matrices(ndof: int, count: int = 4) -> Estimate:
    """``count`` dense real ``2N × 2N`` matrices of a state-space model of N coordinates
    (A, its copy in the eigensolver, the eigenvectors, a workspace); time of one dense
    eigen-decomposition, O((2N)³).
    """
    n = 2 * ndof
    return Estimate(f"{count} dense {n:,} × {n:,} matrices", float(count) * n * n * _F8,
                    1e-9 * 10 * n**3)


def report(ndof: int, bode_points: int = 1000, chirp_seconds: float = 1.0,
           sample_rate: float = 5000.0) -> Estimate:
    """The report of a design of ``ndof`` coordinates: its frequency responses (both
    formulations, a few outputs) and the chirp simulation, the largest parts of it."""
    fr = frequency_response(bode_points, ndof, outputs=4)
    sim = time_simulation(chirp_seconds, sample_rate, ndof, outputs=1)
    return Estimate(f"a report of a {ndof:,}-coordinate model", max(fr.memory, sim.memory),
                    2 * fr.seconds + sim.seconds)
