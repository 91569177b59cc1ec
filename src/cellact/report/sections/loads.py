"""Report section: the load, and the resonance-tuning study of the flapping wing (Sec. V-B)."""

from __future__ import annotations

import html

from cellact.analysis.frequency import log_grid
from cellact.analysis.wing_mass import wing_mass_study
from cellact.design.load import FlappingWingLoad
from cellact.paper import FLAPPING
from cellact.plots.dynamics import bode_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.tables import Table

TITLE = "Load and resonance tuning"

_WHY = """
<p>Why the first modes differ from the paper's: the paper's formulation writes eq. (16)'s
k<sub>33</sub> = k<sub>w</sub> while its matrices are half the energy ones
(T* = q̇ᵀmq̇); in that convention k<sub>33</sub> should be k<sub>w</sub>/2. As printed it is a
wing spring of 2k<sub>w</sub> = 22 N/m, and the derived model with 22 N/m gives exactly the
paper formulation's frequencies (test_printed_k33_is_a_doubled_wing_spring). The measured
frequencies sit near the paper's, so the wing's real spring is nearer 22 N/m than the
11 N/m printed: k<sub>w</sub> was set within the slipped model. The remaining gap for the half
mass comes from how the wing mode and the actuator's first mode (≈38 Hz once m<sub>c</sub> loads
link 4) repel each other: with the lighter wing the two are close, and which branch is
called "the lowest mode" matters.</p>
"""


def build(context: Context) -> Section:
    """The load's parameters; for a flapping wing, modes and responses for three wing masses."""
    section = Section("load", TITLE)
    design = context.design
    load = design.load
    if load is None:
        section.blocks.append("<p>No load: the chain's output is free.</p>")
        return section
    section.blocks.append(f"<p>Load: {html.escape(load.kind)} on link 4 of the top unit.</p>")
    if not isinstance(load, FlappingWingLoad):
        return section
    nominal = load.wing_mass
    masses = [nominal / 2, nominal, 2 * nominal]
    study = wing_mass_study(design, masses, log_grid(5.0, 500.0, 800))
    rows = []
    for i, (m_w, theory, measured) in enumerate(zip(masses[::-1], FLAPPING.theory[::-1],
                                                    FLAPPING.measured[::-1], strict=True)):
        j = len(masses) - 1 - i
        mine = [f"{study.frequencies[n][j][0]:.4g} Hz" for n in study.frequencies]
        rows.append((f"{m_w * 1e3:.3g} g", f"{theory:.3g} Hz", f"{measured:.3g} Hz", *mine))
    section.blocks.append(Table(
        "First mode for the wing mass doubled, nominal and halved",
        ("m_w", "paper, theory", "paper, measured",
         *(f"this model, {n}" for n in study.frequencies)), tuple(rows),
        note=f"k_w = {load.wing_stiffness:g} N/m, m_c = {load.coupling_mass * 1e3:g} g "
             f"({FLAPPING.source}; the paper's half mass is 0.22 g)."))
    section.blocks.append(_WHY)
    fr = study.response
    section.blocks.append(Plot(
        "wing_mass_bode", "Output (the wing coupling, link 4) over voltage for the three wing "
        "masses, derived formulation (the paper's Figs. 10-11).",
        bode_figure(fr, [f"m_w = {m * 1e3:.3g} g" for m in masses], "wing coupling / voltage")))
    section.summary = {
        "wing_masses_kg": masses,
        "first_mode_hz": {n: f[:, 0].tolist() for n, f in study.frequencies.items()},
        "all_modes_hz": {n: f.tolist() for n, f in study.frequencies.items()},
        "paper_theory_hz": list(FLAPPING.theory), "paper_measured_hz": list(FLAPPING.measured),
    }
    return section
