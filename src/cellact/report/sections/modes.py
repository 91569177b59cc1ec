"""Report section: natural modes and zeros, next to the paper's theory and measurement."""

from __future__ import annotations

from typing import TYPE_CHECKING

from cellact.analysis.paper_check import required_m11_k11
from cellact.paper import PROTOTYPE_MODES
from cellact.plots.dynamics import mode_shapes_figure
from cellact.report.builder import Context, Plot, Section, Sub
from cellact.report.jsonify import modes_json
from cellact.report.tables import agreement, hz, modes_table, paper_modes_table
from cellact.units import format_number

if TYPE_CHECKING:
    from cellact.analysis.modes import ModesResult

TITLE = "Modes"

def _why(context: Context, derived: ModesResult) -> str:
    """Why the frequencies differ from the paper's: every agreement computed here."""
    pm = PROTOTYPE_MODES
    f1, f2 = derived.natural_frequencies_hz[:2]
    zero = derived.zeros_hz[0] if len(derived.zeros_hz) else float("nan")
    rm, rk = required_m11_k11(context.linear_models["derived"], *pm.theory_modes)
    paper = context.modes.get("paper")
    same = ""
    if paper is not None and len(paper.natural_frequencies_hz) >= 2:
        spread = max(abs(a / b - 1) for a, b in zip(paper.natural_frequencies_hz[:2],
                                                    (f1, f2), strict=True))
        same = (" in both formulations (they agree to 6 digits: the printed matrices are "
                "half of the energy-convention ones, which leaves frequencies unchanged)"
                if spread < 1e-6 else
                f"; the paper's formulation differs from it by up to "
                f"{format_number(spread * 100, 2, '%')}")
    zero_words = agreement(zero, pm.theory_zero)
    zero_note = (", so k<sub>y</sub> and m<sub>p</sub> are as printed"
                 if zero_words.startswith("within") else "")
    return f"""
<p>Why this model's frequencies differ from the paper's (details in docs/paper-errata.md):</p>
<ul>
<li><b>Theory ({hz(pm.theory_modes[0])} / {hz(pm.theory_modes[1])}).</b> Table I as printed,
with eq. (14) given its missing square on l<sub>1</sub>, gives {hz(f1)} and {hz(f2)}{same}.
The zero, √(k<sub>22</sub>/m<sub>22</sub>) = {hz(zero)}, is {zero_words} the paper's
{hz(pm.theory_zero)}{zero_note}. To reproduce {hz(pm.theory_modes[0])} and
{hz(pm.theory_modes[1])} together, m<sub>11</sub> and k<sub>11</sub> would have to be
{format_number(rm, 3)} and {format_number(rk, 3)} times their Table I values; docs/paper-errata.md
lists the single slips tried. The paper's theoretical curve was probably computed with
parameters other than those printed.</li>
<li><b>Measurement ({hz(pm.measured_modes[0])} / {hz(pm.measured_modes[1])}, zero
{hz(pm.measured_zero)}).</b> This model's first mode is {agreement(f1, pm.measured_modes[0])}
the measured one, its second {agreement(f2, pm.measured_modes[1])} and its zero
{agreement(zero, pm.measured_zero)}. The paper names the reasons: the model has no
damping, unmodelled wiring stiffens the real system, the flexures' axial compliance and
mass are neglected, the torsional-spring approximation is rough for a long L<sub>f</sub>,
and k<sub>y</sub> and m<sub>p</sub> are uncertain. Fitting k<sub>x</sub>, k<sub>y</sub> to
measured data is the identification section's job.</li>
</ul>
"""


def build(context: Context) -> Section:
    """Modes tables, the comparison with the paper, and mode-shape drawings."""
    section = Section("modes", TITLE)
    if not context.modes:
        section.reason = "no dynamic model: the outermost layer is a lumped unit"
        return section
    design = context.design
    section.blocks.append(Sub("Natural frequencies"))
    for result in context.modes.values():
        section.blocks.append(modes_table(result))
    derived = context.modes.get("derived")
    if (design.reference == "paper-prototype" and design.chain.units == 1
            and design.load is None and derived is not None
            and len(derived.natural_frequencies_hz) >= 2):
        section.blocks += [Sub("Against the paper's prototype"),
                           paper_modes_table(context.modes), _why(context, derived)]
    elif design.chain.units > 1 and derived is not None:
        section.blocks.append(
            f"<p>A chain of {design.chain.units} units has {derived.total_modes} modes "
            "(Sec. VI): a low band in which the units' strokes move together, with one more "
            "sign change along the chain per mode, and a high band in which the suspended "
            "masses move against their rhombi.</p>")
    if derived is not None:
        section.blocks.append(Sub("Mode shapes"))
    outer = design.outermost
    if derived is not None:
        section.blocks.append(Plot(
            "mode_shapes", "Mode shapes of the lowest modes (derived formulation): a single "
            "unit drawn at rest (dashed) and deformed (solid, motion scaled), the suspended "
            "mass in orange and the load above it (the wing on its spring, at the same "
            "scale); a chain as its unit strokes along the chain, one panel per mode.",
            mode_shapes_figure(derived, outer.theta0, outer.oblique_link_length)))  # type: ignore[union-attr]
    section.summary = {name: modes_json(r) for name, r in context.modes.items()}
    if design.reference == "paper-prototype":
        section.summary["paper_values"] = {
            "theory_modes_hz": list(PROTOTYPE_MODES.theory_modes),
            "theory_zero_hz": PROTOTYPE_MODES.theory_zero,
            "measured_modes_hz": list(PROTOTYPE_MODES.measured_modes),
            "measured_zero_hz": PROTOTYPE_MODES.measured_zero}
    return section
