"""Report section: frequency response of Δr4 to the voltage, by each formulation."""

from __future__ import annotations

import numpy as np

from cellact.analysis.frequency import frequency_response, log_grid
from cellact.plots.dynamics import bode_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.tables import Table

TITLE = "Frequency response"


def build(context: Context) -> Section:
    """Bode plot of output/voltage (the experiment's band, 0.3-500 Hz)."""
    section = Section("frequency_response", TITLE)
    if not context.linear_models:
        section.blocks.append("<p>No dynamic model: the outermost layer is a lumped unit.</p>")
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
    section.blocks.append(
        f"<p>Δr<sub>4</sub>/V with {context.design.damping.model} damping"
        + (f" (ζ = {context.design.damping.ratio:g})" if context.design.damping.model == "modal"
           else "") + ". ▼ resonances, ▲ antiresonances. The paper's formulation drives the "
        "rhombus with half the force of the derived one (eqs. 8 and 10 halve it twice; "
        "docs/paper-errata.md), so its curve lies 6 dB lower.</p>")
    section.blocks.append(Plot("bode", "Bode plot of output displacement over voltage.",
                               bode_figure(joined, [f"{n} formulation" for n in names])))
    rows = []
    for n, r in responses.items():
        h = r.response[0]
        rows.append((n, f"{abs(h[0]):.4g} {r.unit}", f"{np.max(np.abs(h)):.4g} {r.unit}",
                     ", ".join(f"{f:.4g}" for f in r.resonances_hz[0]),
                     ", ".join(f"{f:.4g}" for f in r.antiresonances_hz[0])))
    section.blocks.append(Table("Response at a glance",
                                ("formulation", "|H| at 0.3 Hz", "peak |H|", "resonances (Hz)",
                                 "antiresonances (Hz)"), tuple(rows)))
    section.summary = {n: {"static_gain": float(abs(r.response[0][0])), "unit": r.unit,
                           "peak_gain": float(np.max(np.abs(r.response[0]))),
                           "resonances_hz": r.resonances_hz[0].tolist(),
                           "antiresonances_hz": r.antiresonances_hz[0].tolist()}
                       for n, r in responses.items()}
    return section
