"""Frequency responses from time records: H1 and H2 with Welch averaging, and coherence.

With x the input and y the output, Welch's averaged spectra give
H1 = P_xy / P_xx (unbiased by output noise) and H2 = P_yy / P_yx (by input noise), and
the coherence γ² = |P_xy|² / (P_xx P_yy) = H1/H2. The mean is removed (``detrend``; the
paper's chirp runs from 0 to 50 V), and the band is kept where the excitation has power:
frequencies with P_xx above ``power_floor`` times its peak, inside fmin..fmax.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import csd, welch

from cellact.errors import DataError
from cellact.measure.records import FRFRecord, TimeRecord

__all__ = ["estimate_frf", "ESTIMATORS"]

ESTIMATORS = ("H1", "H2")


def estimate_frf(record: TimeRecord, fmin: float = 0.3, fmax: float | None = None,
                 segment_s: float | None = None, window: str = "hann", overlap: float = 0.5,
                 estimator: str = "H1", detrend: str = "constant",
                 power_floor: float = 1e-4) -> FRFRecord:
    """Estimate output/input of a record.

    Parameters
    ----------
    fmin, fmax : float
        Band, Hz (fmax defaults to 0.45 × the sample rate).
    segment_s : float, optional
        Welch segment length, s (default: long enough for 4 cycles of fmin, or the record).
    window, overlap : str, float
        Window (scipy name) and fractional overlap of the segments.
    estimator : str
        ``H1`` or ``H2``.
    detrend : str
        ``constant`` (remove each segment's mean) or ``linear``.

    Raises
    ------
    DataError
        When the record is too short for ``fmin``, or the excitation has no power in band.
    """
    if estimator not in ESTIMATORS:
        raise DataError(f"estimator {estimator!r}: expected H1 or H2")
    if not 0 <= overlap < 1:
        raise DataError(f"overlap {overlap:g}: expected a fraction from 0 to below 1")
    fs = record.sample_rate
    fmax = 0.45 * fs if fmax is None else fmax
    if not 0 < fmin < fmax:
        raise DataError(f"band {fmin:g} Hz to {fmax:g} Hz: expected 0 < fmin < fmax")
    if fmax > fs / 2:
        raise DataError(f"fmax = {fmax:g} Hz is above the Nyquist frequency {fs / 2:g} Hz")
    if record.duration < 1.0 / fmin:
        raise DataError(f"{record.source}: {record.duration:.4g} s of data is too short for "
                        f"{fmin:g} Hz (at least {1 / fmin:.4g} s, one period)")
    seg = segment_s if segment_s is not None else min(record.duration, 4.0 / fmin)
    nperseg = int(min(len(record.time), max(16, round(seg * fs))))
    noverlap = int(overlap * nperseg)
    kw = {"fs": fs, "window": window, "nperseg": nperseg, "noverlap": noverlap,
          "detrend": detrend}
    try:
        f, pxx = welch(record.input, **kw)
        _, pyy = welch(record.output, **kw)
        _, pxy = csd(record.input, record.output, **kw)
    except ValueError as exc:
        raise DataError(f"FRF estimation: {exc}") from None
    keep = (f >= fmin) & (f <= fmax) & (pxx > power_floor * np.max(pxx))
    if np.count_nonzero(keep) < 3:
        raise DataError(f"{record.source}: the input has no power between {fmin:g} and "
                        f"{fmax:g} Hz")
    h = pxy / pxx if estimator == "H1" else pyy / np.conj(pxy)
    coherence = np.abs(pxy) ** 2 / (pxx * pyy)
    return FRFRecord(f[keep], h[keep], record.source, np.clip(coherence[keep], 0, 1),
                     estimator)
