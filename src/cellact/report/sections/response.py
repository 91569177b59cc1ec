"""Report section: the experiment's chirp, nonlinear beside linear."""

from __future__ import annotations

import html

import numpy as np

from cellact.analysis.excitation import drive_signal
from cellact.analysis.signals import EXPERIMENT_CHIRP
from cellact.analysis.simulate import simulate
from cellact.plots.dynamics import time_response_figure
from cellact.report.builder import Context, Plot, Section

TITLE = "Chirp response"
DURATION = 1.0
SAMPLE_RATE = 5000.0
MAX_UNITS = 200


def build(context: Context) -> Section:
    """1 s of the experiment's chirp (0.3-500 Hz) at the largest level inside the design's
    linear range, through both models."""
    section = Section("chirp_response", TITLE)
    design = context.design
    if not context.linear_models:
        section.blocks.append("<p>No dynamic model: the outermost layer is a lumped unit.</p>")
        return section
    if design.chain.units > MAX_UNITS:
        section.blocks.append(f"<p>Not simulated here for a chain of {design.chain.units} "
                              f"units (over {MAX_UNITS}); use cellact simulate.</p>")
        return section
    drive = drive_signal(design, "chirp", DURATION)
    sim = simulate(design, drive.signal, DURATION, SAMPLE_RATE)
    level = f"{EXPERIMENT_CHIRP['v_min']:g}-{drive.level:.3g} V"
    times = EXPERIMENT_CHIRP["v_max"] / (drive.level - EXPERIMENT_CHIRP["v_min"])
    section.blocks.append(
        f"<p>The chirp of Sec. IV-B (0.3-500 Hz over {DURATION:g} s) at {html.escape(level)}: "
        f"the largest level in {html.escape(drive.range_note)}. The paper's experiment "
        f"drives 0-{EXPERIMENT_CHIRP['v_max']:g} V, {times:.3g} times as much; run it with "
        "<code>cellact simulate --input experiment</code>. The nonlinear model keeps the "
        "exact trigonometry; the linear one is the rest linearisation, and inside the linear "
        "range the two agree.</p>")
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
