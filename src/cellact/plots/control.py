"""Figures of the closed loops: step responses and the resonant drive."""

from __future__ import annotations

from matplotlib.figure import Figure

__all__ = ["servo_figure", "resonance_figure"]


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
