"""Figures of the electrical port: the admittance, and power and efficiency against frequency.

Each function takes a result of :mod:`cellact.analysis.impedance` or
:mod:`cellact.analysis.power` and returns a ``matplotlib.figure.Figure``; none computes
physics (``docs/transducer.md``).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from cellact.analysis.impedance import ImpedanceResult
from cellact.analysis.power import MUSCLE_POWER_DENSITY, PowerResult

__all__ = ["admittance_figure", "power_figure"]


def admittance_figure(result: ImpedanceResult, title: str = "") -> Figure:
    """|Y| (log) and the phase of Y (deg) against frequency, with the short-circuit
    resonances (▼) and open-circuit antiresonances (▲) inside the band, and the blocked
    capacitance's line jωC0 (dotted)."""
    fig = Figure(figsize=(6.8, 5.4), layout="constrained")
    mag_ax, ph_ax = fig.subplots(2, 1, sharex=True)
    f = result.frequency_hz
    mag_ax.loglog(f, result.magnitude, label="|Y|")
    mag_ax.loglog(f, 2 * np.pi * f * result.blocked_capacitance, ":", color="0.4",
                  label="ωC0 (blocked)")
    ph_ax.semilogx(f, result.phase_deg, label="phase of Y")
    lo, hi = f[0], f[-1]
    for freqs, marker, label in ((result.resonances_hz, "v", "resonance (short circuit)"),
                                 (result.antiresonances_hz, "^", "antiresonance (open circuit)")):
        inside = freqs[(freqs >= lo) & (freqs <= hi)]
        if len(inside):
            ys = np.exp(np.interp(np.log(inside), np.log(f), np.log(result.magnitude)))
            mag_ax.plot(inside, ys, marker, ms=7, mfc="none", color="C3" if marker == "v"
                        else "C2", label=label)
    mag_ax.set_ylabel("|Y| (S)")
    ph_ax.set_ylabel("phase (deg)")
    ph_ax.set_xlabel("frequency (Hz)")
    mag_ax.set_title(title or "electrical admittance Y = I/V")
    for ax in (mag_ax, ph_ax):
        ax.grid(True, which="both", alpha=0.3)
    mag_ax.legend(fontsize="small")
    return fig


def power_figure(result: PowerResult, amplitude_index: int = -1, title: str = "") -> Figure:
    """At one drive amplitude: the amplifier's real and reactive power and the load power
    (W, log), and the efficiency (%) and power density (W/kg, log, beside muscle's band)
    against frequency. Points outside the voltage or hinge-stress limits are drawn dashed."""
    fig = Figure(figsize=(6.8, 6.0), layout="constrained")
    p_ax, e_ax = fig.subplots(2, 1, sharex=True)
    i = amplitude_index
    f = result.frequency_hz
    ok = result.within_limits[i]
    for values, label in ((result.real_power[i], "real power P"),
                          (np.abs(result.reactive_power[i]), "|reactive power|"),
                          (result.load_power[i], "load power")):
        line, = p_ax.loglog(f, np.where(ok, values, np.nan), label=label)
        if not np.all(ok):
            p_ax.loglog(f, np.where(ok, np.nan, values), "--", color=line.get_color(),
                        label=f"{label}, beyond the limits")
    e_ax.semilogx(f, 100 * result.efficiency[i], label="efficiency (%)", color="C3")
    e_ax.set_ylabel("efficiency (%)")
    d_ax = e_ax.twinx()
    d_ax.semilogx(f, result.power_density[i], color="C4", label="power density (W/kg)")
    d_ax.axhspan(*MUSCLE_POWER_DENSITY, color="C4", alpha=0.12, label="muscle, 50-300 W/kg")
    d_ax.set_yscale("log")
    d_ax.set_ylabel("load power / actuator mass (W/kg)")
    p_ax.set_ylabel("power (W, var)")
    e_ax.set_xlabel("frequency (Hz)")
    amp = result.amplitude_v[i]
    p_ax.set_title(title or f"drive {result.bias_voltage:g} V ± {amp:.4g} V "
                   f"({2 * amp:.4g} V peak to peak)")
    for ax in (p_ax, e_ax):
        ax.grid(True, which="both", alpha=0.3)
    p_ax.legend(fontsize="small")
    handles = e_ax.get_legend_handles_labels()
    more = d_ax.get_legend_handles_labels()
    e_ax.legend(handles[0] + more[0], handles[1] + more[1], fontsize="small")
    return fig
