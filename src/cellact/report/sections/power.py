"""Report section: the stacks as a transducer: admittance, power and efficiency
(docs/transducer.md)."""

from __future__ import annotations

import html

import numpy as np

from cellact.analysis.frequency import log_grid
from cellact.analysis.impedance import analyze_impedance
from cellact.analysis.power import MUSCLE_POWER_DENSITY, analyze_power, power_map
from cellact.plots.transducer import admittance_figure, power_figure
from cellact.report.builder import Context, Plot, Section, Sub
from cellact.report.tables import Table, hz, show
from cellact.units import format_number

TITLE = "Electrical port, power and efficiency"
#: The band of the section's figures and of its search for the best points, Hz.
BAND = (1.0, 500.0)
#: Frequencies and amplitudes of that search (kept small: the report runs every section).
GRID_POINTS, GRID_AMPLITUDES = 120, 8


def _w(value: float, unit: str = "W") -> str:
    return format_number(value, 4, unit)


def build(context: Context) -> Section:
    """The admittance at rest; power at the first resonance and the full unipolar swing."""
    section = Section("power", TITLE)
    design = context.design
    if design.stack.capacitance is None:
        section.reason = ("the design gives no stack capacitance (stack.capacitance), so the "
                          "electrical port is not modelled")
        return section
    if "derived" not in context.linear_models:
        section.reason = "no dynamic model: the outermost layer is a lumped unit"
        return section
    imp = analyze_impedance(design, log_grid(0.3, BAND[1], 800))
    section.blocks.append(Sub("Admittance"))
    section.blocks.append(
        f"<p>The {imp.stacks} stacks in parallel as one electrical port (IEEE Std 176 "
        "lumped; docs/transducer.md): blocked capacitance "
        f"C<sub>0</sub> = {show(imp.blocked_capacitance, 'capacitance')}, datasheet "
        f"{show(imp.free_capacitance, 'capacitance')}; the model's low-frequency capacitance "
        f"is {show(imp.model_free_capacitance, 'capacitance')}. tan δ<sub>e</sub> = "
        f"{format_number(imp.dielectric_loss_tangent, 3)}, tan δ<sub>m</sub> = "
        f"{format_number(imp.mechanical_loss_tangent, 3)}, acting on {imp.stack_share}.</p>")
    band = imp.in_band()
    rows = tuple((str(i + 1), hz(fs), hz(fp), format_number(k, 3))
                 for i, (fs, fp, k, inside) in enumerate(zip(
                     imp.resonances_hz, imp.antiresonances_hz, imp.coupling, band, strict=True))
                 if inside)
    section.blocks.append(Table("Resonances, antiresonances and effective coupling",
                                ("mode", "f_s (short circuit)", "f_p (open circuit)", "k_eff"),
                                rows, note="k_eff² = (f_p² - f_s²)/f_p² (eq. T8)."))
    section.blocks.append(Plot("admittance", "Electrical admittance |Y| and its phase at 0 V "
                               "bias; ▼ short-circuit resonances, ▲ open-circuit "
                               "antiresonances; dotted, the blocked capacitance alone.",
                               admittance_figure(imp, f"{design.name}: admittance")))
    first = analyze_power(design)  # first resonance, the largest swing about V_max/2
    grid = power_map(design, BAND, GRID_POINTS, GRID_AMPLITUDES)
    curve = analyze_power(design, grid.frequency_hz, first.amplitude_v)
    p = first.point(0, 0)
    section.blocks.append(Sub("Power and efficiency"))
    lo, hi = MUSCLE_POWER_DENSITY
    section.blocks.append(
        f"<p>Drive {show(first.bias_voltage, 'voltage')} ± {show(p.amplitude_v, 'voltage')} "
        f"({format_number(2 * p.amplitude_v, 4, 'V')} peak to peak) at the first resonance at "
        f"that bias, {hz(p.frequency_hz)}. Muscle gives {lo:g}-{hi:g} W/kg.</p>")
    rows2 = (("amplifier real / reactive power",
              f"{_w(p.real_power)} / {_w(float(first.reactive_power[0, 0]), 'var')}"),
             ("peak current", _w(p.peak_current, "A")),
             ("power into the load", _w(p.load_power)),
             ("losses: structure / dielectric / stack",
              f"{_w(float(first.structural_loss[0, 0]))} / "
              f"{_w(float(first.dielectric_loss[0, 0]))} / {_w(float(first.stack_loss[0, 0]))}"),
             ("efficiency", show(p.efficiency, "fraction", 3)),
             ("power density", f"{_w(p.load_power / first.mass, 'W/kg')} (actuator "
                               f"{show(first.mass, 'mass')})"),
             ("peak hinge stress", show(p.hinge_stress, "stress", 3)
              + ("" if first.within_limits[0, 0] else " (over the limit)")))
    section.blocks.append(Table("At the first resonance", ("", "value"), rows2))
    note = first.linearity_note()
    if note:
        section.blocks.append(f'<p class="warning">{html.escape(note[0].upper() + note[1:])}.'
                              "</p>")
    if not np.any(grid.load_power > 0):
        section.blocks.append("<p>The design's load takes no power (no load damper or wing "
                              "drag), so there is no efficiency to maximise: the amplifier's "
                              "power all goes into the losses.</p>")
    else:
        best_rows = []
        for label, q in (("best efficiency", grid.best_efficiency),
                         ("largest load power", grid.largest_power)):
            if q is None:
                best_rows.append((label, "none inside the limits", "", "", ""))
            else:
                best_rows.append((label, hz(q.frequency_hz),
                                  format_number(2 * q.amplitude_v, 4, "V") + " pp",
                                  show(q.efficiency, "fraction", 3), _w(q.load_power)))
        section.blocks.append(Table(
            f"Best points within the voltages and the hinges' yield, {hz(BAND[0])} to "
            f"{hz(BAND[1])}", ("", "frequency", "swing", "efficiency", "load power"),
            tuple(best_rows), note=f"{GRID_POINTS} log-spaced frequencies with the "
                                   f"resonances and antiresonances, {GRID_AMPLITUDES} "
                                   "amplitudes."))
    section.blocks.append(Plot("power", "Real, reactive and load power, efficiency and power "
                               "density against frequency at the largest swing; dashed: beyond "
                               "the voltage or hinge-stress limits.",
                               power_figure(curve, 0, f"{design.name}: power")))
    section.summary = {
        "blocked_capacitance_F": imp.blocked_capacitance,
        "resonances_hz": [float(x) for x in imp.resonances_hz[band]],
        "antiresonances_hz": [float(x) for x in imp.antiresonances_hz[band]],
        "coupling": [float(x) for x in imp.coupling[band]],
        "first_resonance": {"frequency_hz": p.frequency_hz, "amplitude_V": p.amplitude_v,
                            "real_power_W": p.real_power,
                            "reactive_power_var": float(first.reactive_power[0, 0]),
                            "peak_current_A": p.peak_current, "load_power_W": p.load_power,
                            "efficiency": p.efficiency,
                            "power_density_W_per_kg": p.load_power / first.mass},
        "notes": list(first.notes)}
    if not np.all(first.within_limits):
        section.blocks.append("<p class='warn'>At the first resonance the drive exceeds a "
                              "limit (voltage or hinge yield).</p>")
    return section
