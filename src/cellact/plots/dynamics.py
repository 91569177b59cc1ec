"""Figures of the dynamics: Bode plots, mode shapes, time responses."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from cellact.analysis.frequency import FrequencyResponse
from cellact.analysis.modes import ModesResult

__all__ = ["bode_figure", "mode_shapes_figure", "time_response_figure"]


def bode_figure(response: FrequencyResponse, labels: Sequence[str] | None = None,
                title: str = "") -> Figure:
    """Magnitude (dB) and phase (deg) against frequency, with resonance (▼) and
    antiresonance (▲) markers."""
    fig = Figure(figsize=(6.8, 5.2), layout="constrained")
    mag_ax, ph_ax = fig.subplots(2, 1, sharex=True)
    labels = labels or [""] * len(response.response)
    f = response.frequency_hz
    for i, label in enumerate(labels):
        line, = mag_ax.semilogx(f, response.magnitude_db[i], label=label or None)
        ph_ax.semilogx(f, response.phase_deg[i], color=line.get_color())
        for marks, sym in ((response.resonances_hz[i], "v"), (response.antiresonances_hz[i], "^")):
            if len(marks):
                mags = np.interp(np.log(marks), np.log(f), response.magnitude_db[i])
                mag_ax.plot(marks, mags, sym, color=line.get_color(), ms=7, mfc="none")
    mag_ax.set_ylabel(f"|H| (dB re 1 {response.unit})")
    ph_ax.set_ylabel("phase (deg)")
    ph_ax.set_xlabel("frequency (Hz)")
    mag_ax.set_title(title or f"{response.output} / {response.input}")
    for ax in (mag_ax, ph_ax):
        ax.grid(True, which="both", alpha=0.3)
    if any(labels):
        mag_ax.legend(fontsize="small")
    return fig


def mode_shapes_figure(result: ModesResult, theta0: float, l1: float,
                       max_modes: int = 4) -> Figure:
    """Mode shapes: the chain drawn deformed (few units) or unit strokes along the chain."""
    modes = result.modes[:max_modes]
    tall = result.units <= 6
    height = 1.0 + 1.0 * result.units if tall else 3.0
    fig = Figure(figsize=(min(4.2 * len(modes), 12.0), min(height, 8.0)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(modes)))
    for ax, mode in zip(axes, modes, strict=True):
        phi, y = mode.shape[0::2], mode.shape[1::2]
        if tall:
            scale = math.radians(4) / max(np.max(np.abs(phi)), 1e-300)
            _draw_chain(ax, theta0, l1, np.zeros_like(phi), np.zeros_like(y), "0.6", "--")
            _draw_chain(ax, theta0, l1, phi * scale, y * scale, "C0", "-")
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_ylabel("mm")
        else:
            stroke = 2 * l1 * np.cos(theta0) * phi
            ax.plot(np.arange(1, len(phi) + 1), stroke / np.max(np.abs(stroke)), ".-", ms=3)
            ax.set_xlabel("unit")
            ax.set_ylabel("unit stroke (normalised)")
            ax.grid(alpha=0.3)
        ax.set_title(f"mode {mode.number}: {mode.frequency_hz:.4g} Hz", fontsize="medium")
    return fig


def _draw_chain(ax, theta0: float, l1: float, phi: np.ndarray, y: np.ndarray,  # noqa: ANN001
                color: str, ls: str) -> None:
    base = 0.0
    side = 0.6 * l1 * math.sin(theta0)
    for p, yp in zip(phi, y, strict=True):
        th = theta0 + p
        c, s = l1 * math.cos(th) * 1e3, l1 * math.sin(th) * 1e3
        sd = side * 1e3
        xs = [0, c, c, 0, -c, -c, 0]
        ys = [base, base + s, base + s + sd, base + 2 * s + sd, base + s + sd, base + s, base]
        ax.plot(xs, ys, color=color, ls=ls, lw=1.4)
        mid = base + s + sd / 2 + yp * 1e3
        ax.add_patch(Rectangle((-0.7 * c, mid - 0.15 * sd), 1.4 * c, 0.3 * sd,
                               color="C1" if ls == "-" else "0.8", alpha=0.6))
        base += 2 * s + sd


def time_response_figure(time: np.ndarray, voltage: np.ndarray,
                         series: dict[str, np.ndarray], title: str = "") -> Figure:
    """Voltage and output displacement (mm) against time, one line per series."""
    fig = Figure(figsize=(6.8, 4.6), layout="constrained")
    v_ax, x_ax = fig.subplots(2, 1, sharex=True, height_ratios=(1, 2))
    v_ax.plot(time, voltage, color="0.3", lw=0.8)
    v_ax.set_ylabel("voltage (V)")
    for label, values in series.items():
        x_ax.plot(time, values * 1e3, lw=0.8, label=label)
    x_ax.set_ylabel("output displacement (mm)")
    x_ax.set_xlabel("time (s)")
    x_ax.legend(fontsize="small")
    for ax in (v_ax, x_ax):
        ax.grid(alpha=0.3)
    v_ax.set_title(title)
    return fig
