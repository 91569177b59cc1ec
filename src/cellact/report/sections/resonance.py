"""Report section: resonant drive by a phase-locked loop (Sec. V-B's suggestion)."""

from __future__ import annotations

from cellact.analysis.closed_loop import resonant_drive
from cellact.design.load import FlappingWingLoad
from cellact.plots.control import resonance_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.tables import Table

TITLE = "Resonant drive"
DURATION, AMPLITUDE = 60.0, 0.5


def build(context: Context) -> Section:
    """A PLL keeps the drive at the first mode as the wing mass doubles half way."""
    section = Section("resonant_drive", TITLE)
    design = context.design
    if not isinstance(design.load, FlappingWingLoad):
        section.blocks.append("<p>Shown for a flapping-wing load.</p>")
        return section
    rd = resonant_drive(design, DURATION, AMPLITUDE, 2 * design.load.wing_mass,
                        sample_rate=250.0)
    ratio = rd.amplitude / rd.fixed_amplitude
    section.blocks.append(
        f"<p>{AMPLITUDE:g} V of drive about {design.stack.max_voltage / 2:g} V; the wing mass "
        f"doubles at {rd.change_time:g} s. The loop is kept slower than the resonator settles "
        "(with 1 % damping, about 0.7 s), so it follows the new mode over seconds.</p>")
    section.blocks.append(Table("PLL against a fixed drive frequency", ("", "value"), (
        ("first mode before / after", f"{rd.natural_frequency_hz[0]:.4g} / "
                                      f"{rd.natural_frequency_hz[1]:.4g} Hz"),
        ("PLL frequency at the end", f"{rd.frequency_hz[-1]:.4g} Hz"),
        ("wing amplitude at the end, PLL / fixed",
         f"{rd.amplitude * 1e3:.3g} mm / {rd.fixed_amplitude * 1e3:.3g} mm"),
        ("amplification by tracking", f"{ratio:.3g}x"))))
    section.blocks.append(Plot("resonant_drive", "PLL frequency and wing displacement; the "
                               "dotted lines are the first modes before and after the change.",
                               resonance_figure(rd)))
    section.summary = {"natural_frequency_hz": list(rd.natural_frequency_hz),
                       "final_frequency_hz": float(rd.frequency_hz[-1]),
                       "amplitude_m": rd.amplitude, "fixed_amplitude_m": rd.fixed_amplitude,
                       "amplification": ratio}
    return section
