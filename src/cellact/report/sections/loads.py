"""Report section: the resonance-tuning study of the flapping wing (Sec. V-B)."""

from __future__ import annotations

from cellact.analysis.frequency import log_grid
from cellact.analysis.modes import analyze_modes
from cellact.analysis.wing_mass import wing_mass_study
from cellact.design.load import FlappingWingLoad
from cellact.design.paths import with_values
from cellact.dynamics.formulations import linearize
from cellact.paper import FLAPPING
from cellact.plots.dynamics import bode_figure
from cellact.report.builder import Context, Plot, Section, Sub
from cellact.report.tables import Table, agreement, hz, show

TITLE = "Load and resonance tuning"


def _why(design: object, load: FlappingWingLoad, paper_first_hz: float | None,
         derived_first_hz: float) -> str:
    """Why the first modes differ from the paper's; the doubled-spring check computed."""
    doubled = with_values(design, {"load.wing_stiffness": 2 * load.wing_stiffness})  # type: ignore[arg-type]
    f_doubled = analyze_modes(linearize(doubled, "derived")).natural_frequencies_hz[0]
    check = nearer = ""
    measured = FLAPPING.measured[1]
    if paper_first_hz is not None:
        paper_nearer = abs(paper_first_hz - measured) < abs(derived_first_hz - measured)
        nearer = (f" The measured nominal first mode, {hz(measured)}, is nearer the paper "
                  "formulation's than this model's: the wing's real spring is nearer "
                  "2k<sub>w</sub> than the k<sub>w</sub> printed, so k<sub>w</sub> was set "
                  "within the slipped model." if paper_nearer else
                  f" The measured nominal first mode, {hz(measured)}, is nearer this model's "
                  "than the paper formulation's.")
        check = (f" The derived model with a wing spring of "
                 f"{show(2 * load.wing_stiffness, 'stiffness')} has its first mode at "
                 f"{hz(f_doubled)}, {agreement(f_doubled, paper_first_hz)} the paper "
                 f"formulation's {hz(paper_first_hz)}.")
    return f"""
<p>Why the first modes differ from the paper's: the paper's formulation writes eq. (16)'s
k<sub>33</sub> = k<sub>w</sub> while its matrices are half the energy ones
(T* = q̇ᵀmq̇); in that convention k<sub>33</sub> should be k<sub>w</sub>/2. As printed it is a
wing spring of 2k<sub>w</sub>.{check}{nearer} The rest of the gap for the half mass comes
from how the wing mode and the actuator's first mode repel each other: with the lighter
wing the two are close, and which branch is called "the lowest mode" matters.</p>
"""


def build(context: Context) -> Section:
    """For a flapping wing: modes and responses for the wing mass halved, nominal, doubled."""
    section = Section("load", TITLE)
    design = context.design
    load = design.load
    if not isinstance(load, FlappingWingLoad):
        section.reason = ("the resonance-tuning study is made for a flapping-wing load; "
                          + ("this design has no load" if load is None else
                             "this design's load is in the Design section"))
        return section
    paper = design.reference == "paper-flapping-wing"
    nominal = load.wing_mass
    masses = [nominal / 2, nominal, 2 * nominal]
    study = wing_mass_study(design, masses, log_grid(5.0, 500.0, 800))
    rows = []
    for j in range(len(masses) - 1, -1, -1):  # doubled, nominal, halved
        mine = [hz(study.frequencies[n][j][0]) for n in study.frequencies]
        if paper:
            theory, measured = FLAPPING.theory[j], FLAPPING.measured[j]
            mine = [f"{m} ({agreement(study.frequencies[n][j][0], measured)} the measured)"
                    for m, n in zip(mine, study.frequencies, strict=True)]
            rows.append((show(masses[j], "mass"), hz(theory), hz(measured), *mine))
        else:
            rows.append((show(masses[j], "mass"), *mine))
    head = ("wing mass m_w", *(("paper, theory", "paper, measured") if paper else ()),
            *(f"this model, {n} formulation" for n in study.frequencies))
    section.blocks.append(
        "<p>The flapping-wing load (Sec. V-A, Fig. 9): a coupling mass "
        f"m<sub>c</sub> = {show(load.coupling_mass, 'mass')} on link 4 and a wing mass "
        f"m<sub>w</sub> = {show(nominal, 'mass')} on a spring k<sub>w</sub> = "
        f"{show(load.wing_stiffness, 'stiffness')}. Changing the wing mass tunes the first "
        "mode, the wingbeat frequency (Sec. V-B).</p>")
    section.blocks += [Sub("First mode against the wing mass"), Table(
        "First mode for the wing mass doubled, nominal and halved", head, tuple(rows),
        note=(f"Paper values from {FLAPPING.source} (Figs. 10-11; the paper's half mass is "
              f"{show(FLAPPING.wing_masses[0], 'mass')})." if paper else ""))]
    if paper:
        paper_first = (float(study.frequencies["paper"][1][0]) if "paper" in study.frequencies
                       else None)
        section.blocks.append(_why(design, load, paper_first,
                                   float(study.frequencies["derived"][1][0])))
    fr = study.response
    section.blocks += [Sub("Responses for the three wing masses"), Plot(
        "wing_mass_bode", "Output (the wing coupling, link 4) over voltage for the three wing "
        "masses, derived formulation" + (" (the paper's Figs. 10-11)." if paper else "."),
        bode_figure(fr, [f"m_w = {show(m, 'mass')}" for m in masses],
                    "wing coupling / voltage"))]
    section.summary = {
        "wing_masses_kg": masses,
        "first_mode_hz": {n: f[:, 0].tolist() for n, f in study.frequencies.items()},
        "all_modes_hz": {n: f.tolist() for n, f in study.frequencies.items()},
    }
    if paper:
        section.summary |= {"paper_theory_hz": list(FLAPPING.theory),
                            "paper_measured_hz": list(FLAPPING.measured)}
    return section
