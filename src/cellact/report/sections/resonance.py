"""Report section: resonant drive by a phase-locked loop (Sec. V-B's suggestion)."""

from __future__ import annotations

import math

from cellact.analysis.closed_loop import resonant_drive
from cellact.design.load import FlappingWingLoad
from cellact.plots.control import resonance_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.tables import Table, agreement, hz, show
from cellact.units import format_number

TITLE = "Resonant drive"
DURATION, AMPLITUDE = 60.0, 0.5


def build(context: Context) -> Section:
    """A PLL keeps the drive at the first mode as the wing mass doubles half way."""
    section = Section("resonant_drive", TITLE)
    design = context.design
    if not isinstance(design.load, FlappingWingLoad):
        section.reason = "the resonant drive is made for a flapping-wing load"
        return section
    rd = resonant_drive(design, DURATION, AMPLITUDE, 2 * design.load.wing_mass,
                        sample_rate=250.0)
    ratio = rd.amplitude / rd.fixed_amplitude
    damping = design.damping
    settle = ""
    if damping.model == "modal" and damping.ratio > 0:
        tau = 1 / (damping.ratio * 2 * math.pi * rd.natural_frequency_hz[1])
        settle = (f" (with {format_number(100 * damping.ratio, 3, '%')} damping at "
                  f"{hz(rd.natural_frequency_hz[1])}, its time constant 1/(ζω) is "
                  f"{show(tau, 'time', 2)})")
    section.blocks.append(
        f"<p>{show(AMPLITUDE, 'voltage')} of drive about "
        f"{show(design.stack.max_voltage / 2, 'voltage')}; the wing mass doubles at "
        f"{show(rd.change_time, 'time')}. The loop is kept slower than the resonator "
        f"settles{settle}, so it follows the new mode over seconds.</p>")
    rows = [
        ("first mode before / after", f"{hz(rd.natural_frequency_hz[0])} / "
                                      f"{hz(rd.natural_frequency_hz[1])}"),
        ("PLL frequency at the end", hz(float(rd.frequency_hz[-1]))),
        ("wing amplitude at the end, PLL / fixed",
         f"{show(rd.amplitude, 'length', 3)} / {show(rd.fixed_amplitude, 'length', 3)}"),
        ("amplification by tracking", f"{format_number(ratio, 3)}×")]
    linear = getattr(rd, "linear_amplitude", math.nan)
    if math.isfinite(linear):
        rows.append(("steady amplitude by the linear model at the final frequency",
                     f"{show(linear, 'length', 3)}; the PLL run's amplitude is "
                     f"{agreement(rd.amplitude, linear)} it"))
    if not getattr(rd, "settled", True):
        rows.append(("settled", "no: the PLL's amplitude was still changing at the end"))
    section.blocks.append(Table("PLL against a fixed drive frequency", ("", "value"),
                                tuple(rows)))
    section.blocks.append(Plot("resonant_drive", "PLL frequency with the first modes before "
                               "(dotted) and after (dashed) the change; wing displacement under "
                               "the PLL and the fixed drive, the PLL's amplitude fitted over "
                               "cycles, and the linear model's steady amplitude (dashed).",
                               resonance_figure(rd)))
    section.summary = {"natural_frequency_hz": list(rd.natural_frequency_hz),
                       "final_frequency_hz": float(rd.frequency_hz[-1]),
                       "amplitude_m": rd.amplitude, "fixed_amplitude_m": rd.fixed_amplitude,
                       "amplification": ratio}
    return section
