"""Frequency responses from time records: H1 and H2 with Welch averaging, and coherence.

With x the input and y the output, Welch's averaged spectra give
H1 = P_xy / P_xx (unbiased by output noise) and H2 = P_yy / P_yx (by input noise), and
the coherence γ² = |P_xy|² / (P_xx P_yy) = H1/H2. The mean is removed (``detrend``; the
paper's chirp runs from 0 to 50 V), and the band is kept where the excitation has power:
frequencies with P_xx above ``power_floor`` times its peak, inside fmin..fmax.

The default segment gives at least :data:`MIN_AVERAGES` averages (at the default 50 %
overlap a record of T seconds holds 8 segments of 2T/9), and never more than 4 periods of
fmin; fewer than :data:`~cellact.measure.records.FEW_AVERAGES` averages give a warning (the
coherence of one segment is 1 by construction).

A sweep spends its time on each frequency once: a linear chirp that starts with the record
passes its lowest frequencies in the first half segment, which only the rising edge of the
first window sees, so an estimate there is biased (measured: 56 % at a 33 Hz peak swept in
the first second of a 24 s linear chirp). A rest of a segment's half before and after the
sweep avoids it (tests/test_time_domain_fit.py), as does a logarithmic or a repeated chirp.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from cellact.errors import DataError
from cellact.measure.records import FRFRecord, TimeRecord

__all__ = ["estimate_frf", "welch_segment", "WelchEstimate", "ESTIMATORS", "MIN_AVERAGES",
           "MAX_KEPT_SAMPLES"]

ESTIMATORS = ("H1", "H2")
#: The default segment leaves at least this many averages.
MIN_AVERAGES = 8
#: Records up to this many samples keep their input and segment spectra, so that a fit can
#: pass its model through the same estimate (:class:`WelchEstimate`) and bootstrap the
#: segments; longer ones are fitted to H itself, with the Jacobian interval only.
MAX_KEPT_SAMPLES = 2**20


@dataclass(frozen=True)
class WelchEstimate:
    r"""How an FRF was estimated from a record, to apply the same estimate to a model.

    A Welch estimate of a lightly damped resonance is biased: each segment's window smears
    the peak over its resolution (the 4 s Hann segments of a 24 s record widen a 2 % peak at
    41 Hz so that a fit finds ζ 9 % high and f0/V 0.4 % low). A model passed through the
    same estimate has the same bias, so fitting it to the estimate removes it: the model's
    output to the measured input is computed by FFT convolution, y = IFFT(H(f) X(f)), zero
    padded to :attr:`padded` samples (the record is taken to start at rest at its first
    voltage, so the model is driven by the change from it), then cut into the same
    segments, detrended, windowed and averaged as the measurement (docs/identification.md,
    "Fitting through the estimator").

    Attributes
    ----------
    input : ndarray
        The record's input samples, V.
    sample_rate : float
        Samples per second.
    nperseg, noverlap : int
        Samples in a segment, and shared by neighbouring segments.
    window, detrend, estimator : str
        The window (scipy name), the detrending and H1 or H2.
    keep : ndarray of bool
        The lines of a segment's spectrum the FRF holds.
    """

    input: NDArray[np.float64]
    sample_rate: float
    nperseg: int
    noverlap: int
    window: str
    detrend: str
    estimator: str
    keep: NDArray[np.bool_]

    @cached_property
    def padded(self) -> int:
        """Samples of the FFT convolution: twice the record, so that the response to its
        end does not wrap onto its start."""
        from scipy.fft import next_fast_len

        return int(next_fast_len(2 * len(self.input), real=True))

    @cached_property
    def grid_hz(self) -> NDArray[np.float64]:
        """The frequencies, Hz, at which :meth:`apply` needs the model's response."""
        return np.asarray(np.fft.rfftfreq(self.padded, 1.0 / self.sample_rate), dtype=float)

    @cached_property
    def _input_spectra(self) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
        """X of the padded record, and X_s of each segment on the kept lines."""
        fx = _segment_spectra(self.input, self.nperseg, self.noverlap, self.window,
                              self.detrend)
        assert fx is not None  # the window was accepted when the estimate was made
        # the record starts at rest at its first voltage: the model sees the change from it
        return np.fft.rfft(self.input - self.input[0], self.padded), fx[:, self.keep]

    def apply(self, response: NDArray[np.complex128]) -> NDArray[np.complex128]:
        """The estimate a noiseless measurement of a system of frequency response
        ``response`` (on :attr:`grid_hz`) would give, on the FRF's lines."""
        x, fx = self._input_spectra
        y = np.fft.irfft(response * x, self.padded)[:len(self.input)]
        fy = _segment_spectra(y, self.nperseg, self.noverlap, self.window, self.detrend)
        assert fy is not None
        fy = fy[:, self.keep]
        if self.estimator == "H2":
            h = np.sum(np.abs(fy) ** 2, axis=0) / np.sum(fx * np.conj(fy), axis=0)
        else:
            h = np.sum(np.conj(fx) * fy, axis=0) / np.sum(np.abs(fx) ** 2, axis=0)
        return np.asarray(h, dtype=complex)


def welch_segment(duration: float, fmin: float, overlap: float = 0.5) -> float:
    """The default Welch segment, s: 4 periods of ``fmin``, shortened so that ``duration``
    holds :data:`MIN_AVERAGES` segments at ``overlap``, but at least one period of fmin.

    K segments of length L at overlap o span L (1 + (K - 1)(1 - o)), so
    L = T / (1 + (K - 1)(1 - o)).
    """
    most = duration / (1 + (MIN_AVERAGES - 1) * (1 - overlap))
    return min(duration, max(min(4.0 / fmin, most), 1.0 / fmin))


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
        Welch segment length, s (default: :func:`welch_segment`).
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
    if detrend not in ("constant", "linear"):
        raise DataError(f"detrend {detrend!r}: expected constant or linear")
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
    seg = segment_s if segment_s is not None else welch_segment(record.duration, fmin, overlap)
    nperseg = int(min(len(record.time), max(16, round(seg * fs))))
    noverlap = int(overlap * nperseg)
    averages = (len(record.time) - noverlap) // (nperseg - noverlap)
    fx = _segment_spectra(record.input, nperseg, noverlap, window, detrend)
    fy = _segment_spectra(record.output, nperseg, noverlap, window, detrend)
    if fx is None or fy is None:
        raise DataError(f"FRF estimation: window {window!r} is not one scipy knows")
    f = np.fft.rfftfreq(nperseg, 1.0 / fs)  # fx, fy: (segments, lines)
    pxx = np.sum(np.abs(fx) ** 2, axis=0)
    pyy = np.sum(np.abs(fy) ** 2, axis=0)
    pxy = np.sum(np.conj(fx) * fy, axis=0)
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
    provenance = {**record.provenance(), "estimator": estimator, "window": window,
                  "segment": f"{nperseg / fs:.6g} s", "overlap": f"{100 * overlap:g} %",
                  "averages": str(averages), "band": f"{f[0]:.6g} Hz to {f[-1]:.6g} Hz"}
    long = len(record.input) > MAX_KEPT_SAMPLES  # too long to keep for the fit
    return FRFRecord(f, h, record.source, np.clip(coherence, 0, 1), estimator,
                     averages=averages, provenance=provenance,
                     segments=None if long else (fx[:, keep], fy[:, keep]),
                     estimate=None if long else WelchEstimate(
                         np.asarray(record.input, dtype=float), fs, nperseg, noverlap, window,
                         detrend, estimator, keep))


def _segment_spectra(x: np.ndarray, nperseg: int, noverlap: int, window: str,
                     detrend: str) -> np.ndarray | None:
    """The spectrum of each of Welch's segments of ``x``, (segments, lines); None for a
    window scipy does not know.

    The segments, detrending and window are Welch's (``scipy.signal.welch``); the constant
    scale factors of a density are left out, as they cancel in H1, H2 and the coherence.
    Keeping the segments apart lets the fit resample them (a bootstrap over segments).
    """
    from scipy.signal import detrend as remove_trend
    from scipy.signal import get_window

    try:
        w = get_window(window, nperseg)
    except ValueError:
        return None
    step = nperseg - noverlap
    count = (len(x) - noverlap) // step
    index = (np.arange(count) * step)[:, None] + np.arange(nperseg)[None, :]  # (segments, nperseg)
    return np.fft.rfft(w * remove_trend(x[index], type=detrend, axis=-1), axis=-1)
