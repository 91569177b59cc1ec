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
    for name, x in (("input", record.input), ("output", record.output)):
        if not np.all(np.isfinite(x)):
            raise DataError(f"{record.source}: the {name} holds NaN or infinite samples")
        if np.ptp(x) == 0:
            raise DataError(f"{record.source}: the {name} is constant ({x[0]:.6g} in every "
                            "sample); a frequency response needs it to vary")
    fs = record.sample_rate
    if not (np.isfinite(fs) and fs > 0):
        raise DataError(f"{record.source}: sample rate {fs:g} Hz; expected a finite rate "
                        "greater than zero")
    fmax = 0.45 * fs if fmax is None else fmax
    if not 0 < fmin < fmax:
        raise DataError(f"band {fmin:g} Hz to {fmax:g} Hz: expected 0 < fmin < fmax")
    if fmax > fs / 2:
        raise DataError(f"fmax = {fmax:g} Hz is above the Nyquist frequency {fs / 2:g} Hz")
    if record.duration < 1.0 / fmin:
        raise DataError(f"{record.source}: {record.duration:.4g} s of data is too short for "
                        f"{fmin:g} Hz (at least {1 / fmin:.4g} s, one period)")
    if segment_s is not None:
        if not (np.isfinite(segment_s) and segment_s > 0):
            raise DataError(f"segment {segment_s:g} s: expected a length greater than zero")
        if segment_s > record.duration * (1 + 1e-9) + 1 / fs:
            raise DataError(f"segment {segment_s:g} s: longer than the record "
                            f"({record.duration:.4g} s)")
        if segment_s * fs < 16:
            raise DataError(f"segment {segment_s:g} s: {segment_s * fs:.3g} samples at "
                            f"{fs:.6g} Hz; expected at least 16")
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
    if np.any(pyy[keep] <= 0) or np.any(pxy[keep] == 0):
        raise DataError(f"{record.source}: the output has no power between {fmin:g} and "
                        f"{fmax:g} Hz")
    f, pxx, pyy, pxy = f[keep], pxx[keep], pyy[keep], pxy[keep]  # the band only: no 0/0
    h = pxy / pxx if estimator == "H1" else pyy / np.conj(pxy)
    coherence = np.abs(pxy) ** 2 / (pxx * pyy)
    return FRFRecord(f, h, record.source, np.clip(coherence, 0, 1), estimator)
