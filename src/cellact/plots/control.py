"""Figures of the closed loops: step responses and the resonant drive."""

from __future__ import annotations

from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

__all__ = ["servo_figure", "resonance_figure", "loop_figure"]


def loop_figure(f, loop_values, analysis, title: str = "") -> Figure:  # noqa: ANN001
    """Bode plot of the loop L with its crossovers, and two Nyquist views.

    The phase is wrapped to (-180°, 180°] as in every Bode figure: a phase crossover is
    where the line breaks at ±180°. The full Nyquist view compresses the radius
    (|L| -> log10(1 + |L|), angles kept, equal aspect) so that loops with integrators stay
    on the page; the critical point -1 is at radius log10 2 there. The second view is L at
    true scale near -1, with the unit circle on which the phase margins are read.
    """
    import numpy as np

    from cellact.plots.dynamics import phase_axis, wrapped_phase

    f = np.asarray(f, dtype=float)
    loop_values = np.asarray(loop_values)
    fig = Figure(figsize=(11.0, 6.6), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.35, 1))
    mag_ax = fig.add_subplot(grid[0, 0])
    ph_ax = fig.add_subplot(grid[1, 0], sharex=mag_ax)
    full_ax = fig.add_subplot(grid[0, 1])
    near_ax = fig.add_subplot(grid[1, 1])
    with np.errstate(divide="ignore"):
        mag_ax.semilogx(f, 20 * np.log10(np.abs(loop_values)), color="C0", label="|L|")
    ph_ax.semilogx(*wrapped_phase(f, loop_values), color="C0", label="phase of L")
    mag_ax.axhline(0, color="k", lw=0.6, label="0 dB")
    marks = []
    for fc in analysis.crossover_hz:
        for ax in (mag_ax, ph_ax):
            line = ax.axvline(fc, color="C2", lw=0.9, ls="--", label=f"gain crossover {fc:.3g} Hz")
        marks.append(line)
    for fp in analysis.phase_crossover_hz:
        for ax in (mag_ax, ph_ax):
            line = ax.axvline(fp, color="C3", lw=0.9, ls=":", label=f"phase crossover {fp:.3g} Hz")
        marks.append(line)
    mag_ax.set_ylabel("|L| (dB)")
    phase_axis(ph_ax)
    ph_ax.set_xlabel("frequency (Hz)")
    mag_ax.set_title(title or "loop")
    mag_ax.legend(handles=[mag_ax.get_lines()[0], *marks[:6]], fontsize="x-small",
                  loc="lower left")

    radius = np.log10(1 + np.abs(loop_values))
    z = radius * np.exp(1j * np.angle(loop_values))
    circle = np.exp(1j * np.linspace(0.0, 2 * np.pi, 361))
    r1 = np.log10(2.0)
    full_ax.plot(z.real, z.imag, color="C0", label="L(j2πf), f > 0")
    full_ax.plot(z.real, -z.imag, color="C0", ls=":", label="f < 0 (mirror)")
    full_ax.plot(r1 * circle.real, r1 * circle.imag, color="0.5", lw=0.8, ls="--",
                 label="|L| = 1")
    full_ax.plot([-r1], [0], "r+", ms=12, mew=2, label="critical point -1")
    full_ax.set_aspect("equal", adjustable="datalim")
    full_ax.set_xlabel("Re L, radius compressed (1)")
    full_ax.set_ylabel("Im L, radius compressed (1)")
    full_ax.set_title("Nyquist, full view (radius compressed)", fontsize="medium")

    near_ax.plot(loop_values.real, loop_values.imag, color="C0", label="L(j2πf), f > 0")
    near_ax.plot(loop_values.real, -loop_values.imag, color="C0", ls=":",
                 label="f < 0 (mirror)")
    near_ax.plot(circle.real, circle.imag, color="0.5", lw=0.8, ls="--", label="|L| = 1")
    near_ax.plot([-1], [0], "r+", ms=12, mew=2, label="critical point -1")
    near_ax.set_xlim(-3.0, 1.0)
    near_ax.set_ylim(-2.0, 2.0)
    near_ax.set_aspect("equal", adjustable="box")
    near_ax.set_xlabel("Re L (1)")
    near_ax.set_ylabel("Im L (1)")
    near_ax.set_title("Nyquist near -1 (true scale)", fontsize="medium")
    near_ax.legend(fontsize="x-small", loc="lower left")
    for a in (mag_ax, ph_ax, full_ax, near_ax):
        a.grid(True, which="both" if a in (mag_ax, ph_ax) else "major", alpha=0.3)
    for a in (full_ax, near_ax):
        a.xaxis.set_major_locator(MaxNLocator(5, steps=[1, 2, 5, 10]))
        a.yaxis.set_major_locator(MaxNLocator(5, steps=[1, 2, 5, 10]))
    return fig


def servo_figure(loop, run) -> Figure:  # noqa: ANN001
    """The linear closed-loop step and, if given, the nonlinear one with its voltage."""
    fig = Figure(figsize=(6.8, 4.6), layout="constrained")
    ax, v_ax = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    if run is not None:
        ax.plot(run.time, run.linear_output / run.reference, label="linear model")
        ax.plot(run.time, run.output / run.reference, "--", label="nonlinear, voltage limits")
        v_ax.plot(run.time, run.voltage, color="0.3", label="drive voltage")
    elif loop.time.size:
        ax.plot(loop.time, loop.response, label="linear model")
    ax.axhline(1.0, color="k", lw=0.6, label="reference")
    ax.set_ylabel("output / reference (1)")
    v_ax.set_ylabel("voltage (V)")
    v_ax.set_xlabel("time (s)")
    ax.legend(fontsize="small")
    for a in (ax, v_ax):
        a.grid(alpha=0.3)
    ax.set_title("closed-loop step" + ("" if loop.stable else " (unstable loop)"))
    return fig


def resonance_figure(rd) -> Figure:  # noqa: ANN001
    """PLL frequency against time with the first modes; the wing displacement under the PLL
    and the fixed drive, the PLL's fitted cycle amplitude, and the linear model's steady
    amplitude at the final frequency."""
    import numpy as np

    fig = Figure(figsize=(7.6, 6.4), layout="constrained")
    f_ax, x_ax = fig.subplots(2, 1, sharex=True, height_ratios=(1, 1.5))
    t_end = float(rd.time[-1])
    f_ax.plot(rd.time, rd.frequency_hz, color="C0", label="PLL drive frequency")
    f_ax.plot([0.0, rd.change_time], [rd.natural_frequency_hz[0]] * 2, color="k", ls=":",
              label=f"first mode before: {rd.natural_frequency_hz[0]:.4g} Hz")
    if rd.change_time < t_end:
        f_ax.plot([rd.change_time, t_end], [rd.natural_frequency_hz[1]] * 2, color="0.4",
                  ls="--", label=f"first mode after: {rd.natural_frequency_hz[1]:.4g} Hz")
    f_ax.set_ylabel("frequency (Hz)")
    f_legend = list(f_ax.get_lines())
    x_ax.plot(rd.time, rd.output * 1e3, lw=0.4, color="C0", label="PLL drive")
    x_ax.plot(rd.time, rd.fixed_output * 1e3, lw=0.4, color="C1",
              label=f"fixed {rd.fixed_frequency_hz:.4g} Hz drive")
    if len(rd.envelope):
        x_ax.plot(rd.envelope_time, rd.envelope * 1e3, color="navy", lw=1.2,
                  label=f"PLL amplitude (fit over cycles): {rd.amplitude * 1e3:.3g} mm at the "
                        "end" + ("" if rd.settled else ", not settled"))
    if np.isfinite(rd.linear_amplitude):
        x_ax.plot([rd.change_time, t_end], [rd.linear_amplitude * 1e3] * 2, color="k",
                  ls="--", lw=1.0,
                  label=f"linear model at {rd.frequency_hz[-1]:.4g} Hz: "
                        f"{rd.linear_amplitude * 1e3:.3g} mm")
    for ax in (f_ax, x_ax):
        ax.axvline(rd.change_time, color="k", lw=0.6, label="wing mass change")
        ax.grid(alpha=0.3)
    x_ax.set_ylabel("wing displacement (mm)")
    x_ax.set_xlabel("time (s)")
    f_ax.legend(handles=f_legend, fontsize="small")
    fig.legend(handles=x_ax.get_lines(), loc="outside lower center", ncols=2,
               fontsize="small")
    f_ax.set_title(f"amplitude at the end: PLL {rd.amplitude * 1e3:.3g} mm, fixed "
                   f"{rd.fixed_amplitude * 1e3:.3g} mm ({rd.amplification:.3g}x)",
                   fontsize="medium")
    return fig
