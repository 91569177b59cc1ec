"""Report section: the experiment's chirp, nonlinear beside linear."""

from __future__ import annotations

import html

import numpy as np

from cellact.analysis.excitation import drive_signal
from cellact.analysis.signals import EXPERIMENT_CHIRP
from cellact.analysis.simulate import simulate
from cellact.plots.dynamics import time_response_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.tables import show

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
        section.reason = "no dynamic model: the outermost layer is a lumped unit"
        return section
    if design.chain.units > MAX_UNITS:
        section.reason = (f"not simulated here for a chain of {design.chain.units} units "
                          f"(over {MAX_UNITS}); cellact simulate runs it")
        return section
    drive = drive_signal(design, "chirp", DURATION)
    sim = simulate(design, drive.signal, DURATION, SAMPLE_RATE)
    c = EXPERIMENT_CHIRP
    level = f"{show(c['v_min'], 'voltage', 3)} to {show(drive.level, 'voltage', 3)}"
    times = c["v_max"] / (drive.level - c["v_min"])
    section.blocks.append(
        f"<p>The chirp of Sec. IV-B ({show(c['f_start'], 'frequency', 3)} to "
        f"{show(c['f_end'], 'frequency', 3)} over {show(DURATION, 'time', 3)}) at "
        f"{html.escape(level)}: the largest level in {html.escape(drive.range_note)}. The "
        f"paper's experiment drives {show(c['v_min'], 'voltage', 3)} to "
        f"{show(c['v_max'], 'voltage', 3)}, {show(times, 'number', 3)} times as much; run it with "
        "<code>cellact simulate --input experiment</code>. The nonlinear model keeps the "
        "exact trigonometry; the linear one is the rest linearisation, and inside the linear "
        "range the two agree.</p>")
    for message in sim.warnings:
        section.blocks.append(f"<p class='warn'>warning: {html.escape(message)}</p>")
    section.blocks.append(Plot(
        "chirp_response", "Output displacement under the chirp, inside the linear range.",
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
