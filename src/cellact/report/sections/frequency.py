"""Report section: frequency response of Δr4 to the voltage, by each formulation."""

from __future__ import annotations

import numpy as np

from cellact.analysis.frequency import frequency_response, interpolated_peak, log_grid
from cellact.plots.dynamics import bode_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.tables import Table, hz
from cellact.units import format_number

TITLE = "Frequency response"


def build(context: Context) -> Section:
    """Bode plot of output/voltage (the experiment's band, 0.3-500 Hz)."""
    section = Section("frequency_response", TITLE)
    if not context.linear_models:
        section.reason = "no dynamic model: the outermost layer is a lumped unit"
        return section
    grid = log_grid(0.3, 500.0, 800)
    names = list(context.linear_models)
    responses = {n: frequency_response(context.linear_models[n], grid) for n in names}
    first = responses[names[0]]
    joined = first.__class__(
        grid, np.concatenate([r.response for r in responses.values()]), first.input,
        first.output, first.unit,
        tuple(r.resonances_hz[0] for r in responses.values()),
        tuple(r.antiresonances_hz[0] for r in responses.values()))
    damping = context.design.damping
    text = (f"<p>Δr<sub>4</sub>/V with {damping.model} damping"
            + (f" (ζ = {format_number(damping.ratio, 3)})" if damping.model == "modal" else "")
            + ". ▼ resonances, ▲ antiresonances.")
    if "derived" in responses and "paper" in responses:
        ratio = abs(responses["paper"].response[0][0]) / abs(responses["derived"].response[0][0])
        text += (" The paper's formulation drives the rhombus with half the force of the "
                 "derived one (eqs. 8 and 10 halve it twice; docs/paper-errata.md): at "
                 f"{hz(grid[0])} its curve lies {format_number(-20 * np.log10(ratio), 3, 'dB')} "
                 "below the derived one.")
    section.blocks.append(text + "</p>")
    section.blocks.append(Plot("bode", "Bode plot of output displacement over voltage.",
                               bode_figure(joined, [f"{n} formulation" for n in names])))
    rows = []
    for n, r in responses.items():
        h = r.response[0]
        rows.append((n, format_number(abs(h[0]), 4, r.unit),
                     format_number(interpolated_peak(grid, h)[1], 4, r.unit),
                     ", ".join(hz(f) for f in r.resonances_hz[0]) or "none",
                     ", ".join(hz(f) for f in r.antiresonances_hz[0]) or "none"))
    section.blocks.append(Table("Response at a glance",
                                ("formulation", f"|H| at {hz(grid[0])}", "peak |H|",
                                 "resonances", "antiresonances"), tuple(rows)))
    section.summary = {n: {"static_gain": float(abs(r.response[0][0])), "unit": r.unit,
                           "peak_gain": interpolated_peak(grid, r.response[0])[1],
                           "resonances_hz": r.resonances_hz[0].tolist(),
                           "antiresonances_hz": r.antiresonances_hz[0].tolist()}
                       for n, r in responses.items()}
    return section
