"""Report section: the experiment's chirp, nonlinear beside linear."""

from __future__ import annotations

import html

import numpy as np

from cellact.analysis.signals import EXPERIMENT_CHIRP, chirp
from cellact.analysis.simulate import simulate
from cellact.plots.dynamics import time_response_figure
from cellact.report.builder import Context, Plot, Section

TITLE = "Chirp response"
DURATION = 1.0
SAMPLE_RATE = 5000.0
MAX_UNITS = 200


def build(context: Context) -> Section:
    """1 s of the experiment's chirp (0.3-500 Hz, 0-50 V) through both models."""
    section = Section("chirp_response", TITLE)
    design = context.design
    if not context.linear_models:
        section.blocks.append("<p>No dynamic model: the outermost layer is a lumped unit.</p>")
        return section
    if design.chain.units > MAX_UNITS:
        section.blocks.append(f"<p>Not simulated here for a chain of {design.chain.units} "
                              f"units (over {MAX_UNITS}); use cellact simulate.</p>")
        return section
    signal = chirp(DURATION, EXPERIMENT_CHIRP["f_start"], EXPERIMENT_CHIRP["f_end"],
                   EXPERIMENT_CHIRP["v_min"], EXPERIMENT_CHIRP["v_max"])
    sim = simulate(design, signal, DURATION, SAMPLE_RATE)
    section.blocks.append(
        f"<p>{html.escape(sim.signal)}, the drive of Sec. IV-B, with "
        f"{design.damping.model} damping. The nonlinear model keeps the exact trigonometry; "
        "the linear one is the rest linearisation. Where they part, the stroke is large "
        "enough for the rhombus angle to change its gain.</p>")
    for message in sim.warnings:
        section.blocks.append(f"<p class='warn'>warning: {html.escape(message)}</p>")
    section.blocks.append(Plot(
        "chirp_response", "Output displacement under the experiment's chirp.",
        time_response_figure(sim.time, sim.voltage,
                             {"nonlinear": sim.nonlinear["output"],
                              "linear": sim.linear["output"]}, sim.signal)))
    nl, li = sim.nonlinear["output"], sim.linear["output"]
    section.summary = {"signal": sim.signal, "duration_s": DURATION,
                       "sample_rate_hz": SAMPLE_RATE,
                       "nonlinear_range_m": [float(np.min(nl)), float(np.max(nl))],
                       "linear_range_m": [float(np.min(li)), float(np.max(li))],
                       "warnings": list(sim.warnings)}
    return section
