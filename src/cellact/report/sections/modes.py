"""Report section: natural modes and zeros, next to the paper's theory and measurement."""

from __future__ import annotations

from cellact.analysis.paper_check import required_m11_k11
from cellact.paper import PROTOTYPE_MODES
from cellact.plots.dynamics import mode_shapes_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.jsonify import modes_json
from cellact.report.tables import modes_table, paper_modes_table

TITLE = "Modes"

_WHY = """
<p>Why this model's frequencies differ from the paper's (details in docs/paper-errata.md):</p>
<ul>
<li><b>Theory (49.3 / 219 Hz).</b> Table I as printed, with eq. (14) given its missing
square on l<sub>1</sub>, gives {f1:.4g} and {f2:.4g} Hz in both formulations (they agree:
the printed matrices are half of the energy-convention ones, which leaves frequencies
unchanged). The zero, √(k<sub>22</sub>/m<sub>22</sub>) = {z:.4g} Hz, matches the paper's
134.7 Hz, so k<sub>y</sub> and m<sub>p</sub> are as printed. No single slip we tried
(eq. 14 without the repair, either flexure count, m<sub>p</sub> halved or doubled, eq. 12
without its ½, I<sub>1</sub> in any unit) reproduces 49.3 and 219 Hz together; to do so
m<sub>11</sub> and k<sub>11</sub> would have to be {rm:.3g} and {rk:.3g} times their Table I values.
The paper's theoretical curve was probably computed with parameters other than those
printed.</li>
<li><b>Measurement (61.1 / 303 Hz, zero 84.1 Hz).</b> The paper names the reasons: the model
has no damping, unmodelled wiring stiffens the real system, the flexures' axial
compliance and mass are neglected, the torsional-spring approximation is rough for a long
L<sub>f</sub>, and the measured zero lies well below √(k<sub>y</sub>/(m<sub>p</sub>/2)):
k<sub>y</sub> and m<sub>p</sub> are uncertain. Fitting k<sub>x</sub>, k<sub>y</sub> to
measured data is the identification tool's job.</li>
</ul>
"""


def build(context: Context) -> Section:
    """Modes tables, the comparison with the paper, and mode-shape drawings."""
    section = Section("modes", TITLE)
    if not context.modes:
        section.blocks.append("<p>No dynamic model: the outermost layer is a lumped unit.</p>")
        return section
    design = context.design
    for result in context.modes.values():
        section.blocks.append(modes_table(result))
    derived = context.modes.get("derived")
    if (design.chain.units == 1 and design.load is None and derived is not None
            and len(derived.natural_frequencies_hz) >= 2):
        section.blocks.append(paper_modes_table(context.modes))
        zero = derived.zeros_hz[0] if len(derived.zeros_hz) else float("nan")
        rm, rk = required_m11_k11(context.linear_models["derived"],
                                  *PROTOTYPE_MODES.theory_modes)
        section.blocks.append(_WHY.format(f1=derived.natural_frequencies_hz[0],
                                          f2=derived.natural_frequencies_hz[1], z=zero,
                                          rm=rm, rk=rk))
    elif design.chain.units > 1:
        section.blocks.append(
            f"<p>A chain of {design.chain.units} units has {2 * design.chain.units} modes "
            "(Sec. VI): a low band in which the units' strokes move together, with one more "
            "sign change along the chain per mode, and a high band in which the suspended "
            "masses move against their rhombi.</p>")
    outer = design.outermost
    if derived is not None:
        section.blocks.append(Plot(
            "mode_shapes", "Mode shapes (derived formulation): the rhombi at rest (dashed) and "
            "deformed (solid, scaled), the suspended masses in orange; for long chains the "
            "unit strokes along the chain.",
            mode_shapes_figure(derived, outer.theta0, outer.oblique_link_length)))  # type: ignore[union-attr]
    section.summary = {name: modes_json(r) for name, r in context.modes.items()}
    section.summary["paper_values"] = {"theory_modes_hz": list(PROTOTYPE_MODES.theory_modes),
                                "theory_zero_hz": PROTOTYPE_MODES.theory_zero,
                                "measured_modes_hz": list(PROTOTYPE_MODES.measured_modes),
                                "measured_zero_hz": PROTOTYPE_MODES.measured_zero}
    return section
