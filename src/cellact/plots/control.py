"""Figures of the closed loops: step responses and the resonant drive."""

from __future__ import annotations

from matplotlib.figure import Figure

__all__ = ["servo_figure", "resonance_figure", "loop_figure"]


def loop_figure(f, loop_values, analysis, title: str = "") -> Figure:  # noqa: ANN001
    """Bode plot of the loop L with its crossovers, and its Nyquist plot.

    The Nyquist plot compresses the radius (|L| -> log10(1 + |L|)) so that loops with
    integrators stay on the page; the critical point -1 is at radius log10 2.
    """
    import numpy as np

    fig = Figure(figsize=(10.0, 4.6), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.3, 1))
    mag_ax = fig.add_subplot(grid[0, 0])
    ph_ax = fig.add_subplot(grid[1, 0], sharex=mag_ax)
    ny_ax = fig.add_subplot(grid[:, 1])
    with np.errstate(divide="ignore"):
        mag_ax.semilogx(f, 20 * np.log10(np.abs(loop_values)))
    ph_ax.semilogx(f, np.degrees(np.unwrap(np.angle(loop_values))))
    mag_ax.axhline(0, color="k", lw=0.6)
    for fc in analysis.crossover_hz:
        mag_ax.axvline(fc, color="C2", lw=0.8, ls="--")
    for fp in analysis.phase_crossover_hz:
        ph_ax.axvline(fp, color="C3", lw=0.8, ls="--")
    mag_ax.set_ylabel("|L| (dB)")
    ph_ax.set_ylabel("angle of L (deg)")
    ph_ax.set_xlabel("frequency (Hz)")
    mag_ax.set_title(title or "loop")
    radius = np.log10(1 + np.abs(loop_values))
    z = radius * np.exp(1j * np.angle(loop_values))
    ny_ax.plot(z.real, z.imag, color="C0")
    ny_ax.plot(z.real, -z.imag, color="C0", ls=":")
    ny_ax.plot([-np.log10(2)], [0], "r+", ms=12, mew=2, label="-1")
    ny_ax.set_aspect("equal")
    ny_ax.set_title("Nyquist (radius log10(1 + |L|))")
    ny_ax.legend(fontsize="small")
    for a in (mag_ax, ph_ax, ny_ax):
        a.grid(alpha=0.3)
    return fig


def servo_figure(loop, run) -> Figure:  # noqa: ANN001
    """The linear closed-loop step and, if given, the nonlinear one with its voltage."""
    fig = Figure(figsize=(6.8, 4.6), layout="constrained")
    ax, v_ax = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    if run is not None:
        ax.plot(run.time, run.linear_output / run.reference, label="linear model")
        ax.plot(run.time, run.output / run.reference, "--", label="nonlinear, voltage limits")
        v_ax.plot(run.time, run.voltage, color="0.3")
    elif loop.time.size:
        ax.plot(loop.time, loop.response, label="linear model")
    ax.axhline(1.0, color="k", lw=0.6)
    ax.set_ylabel("output / reference")
    v_ax.set_ylabel("voltage (V)")
    v_ax.set_xlabel("time (s)")
    ax.legend(fontsize="small")
    for a in (ax, v_ax):
        a.grid(alpha=0.3)
    ax.set_title("closed-loop step" + ("" if loop.stable else " (unstable loop)"))
    return fig


def resonance_figure(rd) -> Figure:  # noqa: ANN001
    """PLL frequency against time with the first modes, and the two strokes."""
    fig = Figure(figsize=(6.8, 5.0), layout="constrained")
    f_ax, x_ax = fig.subplots(2, 1, sharex=True)
    f_ax.plot(rd.time, rd.frequency_hz, label="PLL drive frequency")
    f_ax.hlines(rd.natural_frequency_hz[0], 0, rd.change_time, colors="k", linestyles=":",
                label="first mode")
    f_ax.hlines(rd.natural_frequency_hz[1], rd.change_time, rd.time[-1], colors="k",
                linestyles=":")
    f_ax.set_ylabel("frequency (Hz)")
    f_ax.legend(fontsize="small")
    x_ax.plot(rd.time, rd.output * 1e3, lw=0.5, label="PLL")
    x_ax.plot(rd.time, rd.fixed_output * 1e3, lw=0.5, label=f"fixed {rd.fixed_frequency_hz:.3g} Hz")
    x_ax.axvline(rd.change_time, color="k", lw=0.6)
    x_ax.set_ylabel("wing displacement (mm)")
    x_ax.set_xlabel("time (s)")
    x_ax.legend(fontsize="small")
    for a in (f_ax, x_ax):
        a.grid(alpha=0.3)
    return fig
