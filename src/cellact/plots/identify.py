"""Figures of identification: measured FRF with coherence, and the fit over it."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from cellact.plots.dynamics import phase_axis, wrapped_phase

__all__ = ["frf_figure", "fit_figure"]


def frf_figure(frf) -> Figure:  # noqa: ANN001
    """Magnitude, phase (wrapped, as in every Bode figure) and coherence of a measured FRF."""
    fig = Figure(figsize=(6.8, 6.0), layout="constrained")
    axes = fig.subplots(3 if frf.coherence is not None else 2, 1, sharex=True)
    mag, ph = axes[0], axes[1]
    mag.loglog(frf.frequency_hz, np.abs(frf.response), lw=1, label="measured |H|")
    ph.semilogx(*wrapped_phase(frf.frequency_hz, frf.response), lw=1, label="measured phase")
    mag.set_ylabel(f"|H| ({frf.unit})")
    phase_axis(ph)
    if frf.coherence is not None:
        axes[2].semilogx(frf.frequency_hz, frf.coherence, lw=1, label="coherence")
        axes[2].set_ylabel("coherence (1)")
        axes[2].set_ylim(0, 1.05)
    axes[-1].set_xlabel("frequency (Hz)")
    mag.set_title(f"{frf.estimator} estimate")
    for a in axes:
        a.grid(True, which="both", alpha=0.3)
    return fig


def fit_figure(frf, result) -> Figure:  # noqa: ANN001
    """Measured and fitted responses overlaid, both phases wrapped to ±180°; shaded where
    the fit is weighted."""
    fig = Figure(figsize=(6.8, 5.2), layout="constrained")
    mag, ph = fig.subplots(2, 1, sharex=True)
    f = frf.frequency_hz
    mag.loglog(f, np.abs(frf.response), lw=1, label="measured")
    mag.loglog(f, np.abs(result.model_response), lw=1.6, label="fitted model")
    ph.semilogx(*wrapped_phase(f, frf.response), lw=1, label="measured phase")
    ph.semilogx(*wrapped_phase(f, result.model_response), lw=1.6, label="fitted model phase")
    weighted = result.weights > 0
    for a in (mag, ph):
        a.fill_between(f, 0, 1, where=weighted, color="C2", alpha=0.12,
                       transform=a.get_xaxis_transform(), label=None)
        a.grid(True, which="both", alpha=0.3)
    mag.set_ylabel(f"|H| ({frf.unit})")
    phase_axis(ph)
    ph.set_xlabel("frequency (Hz)")
    mag.legend(fontsize="small")
    mag.set_title("fit (green: weighted bands)")
    return fig
