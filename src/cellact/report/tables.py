"""Tables in the units people read, shared by the command line and the HTML report."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from cellact.design.fields import specs
from cellact.design.rhombus import RhombusLayer
from cellact.paper import PROTOTYPE_MODES, PROTOTYPE_STATICS
from cellact.units import format_quantity

if TYPE_CHECKING:  # for the annotations only: analysis.modes imports SciPy
    from cellact.analysis.modes import ModesResult
    from cellact.design.chain import Design
    from cellact.statics.performance import StaticsResult

__all__ = ["Table", "show", "design_tables", "statics_tables", "paper_statics_table",
           "modes_table", "paper_modes_table"]


@dataclass(frozen=True)
class Table:
    """A titled table of text cells."""

    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""
    key: str = field(default="")


def show(value: float | None, kind: str, digits: int = 4) -> str:
    """A value in its display unit; fractions as percent; ``None`` as a dash."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if kind == "fraction":
        return f"{100 * value:.{digits}g} %"
    if kind == "count":
        return str(value)
    return format_quantity(value, kind, digits)


def _rows(obj: Any, prefix: str) -> list[tuple[str, ...]]:
    rows: list[tuple[str, ...]] = []
    parts = []
    for name, spec in specs(type(obj)).items():
        value = getattr(obj, name)
        if spec.role == "part":
            if value is not None:
                parts.append((name, value))
            continue
        if value is None:
            continue
        text = show(value, spec.kind, 6) if spec.kind is not None else str(value)
        rows.append((f"{prefix}{name}", spec.symbol, text, spec.doc))
    for name, value in parts:
        rows += _rows(value, f"{prefix}{name}.")
    return rows


def design_tables(design: Design) -> list[Table]:
    """The resolved design: one table per part, derived values marked as such."""
    cols = ("key", "symbol", "value", "meaning")
    stack = design.stack
    tables = [Table("stack", cols, tuple(_rows(stack, "stack.") + [
        ("stack stiffness (derived)", "k_pzt", show(stack.stiffness, "stiffness"),
         "blocked force / free displacement"),
        ("β (derived)", "β", show(stack.displacement_per_volt, "displacement_per_volt"),
         "N_film d33 = free displacement / V_max"),
    ]))]
    for k, layer in enumerate(design.layers, start=1):
        rows = [(f"layer{k}.kind", "", layer.kind, "rhombus or lumped"),
                *_rows(layer, f"layer{k}.")]
        if isinstance(layer, RhombusLayer):
            rows += [
                ("apex hinge stiffness (derived)", "k_a", show(layer.k_a, "torsional_stiffness"),
                 "E b t_f³ / (12 L_f), eq. (2)"),
                ("corner hinge stiffness (derived)", "k_c",
                 show(layer.k_c, "torsional_stiffness"), "eq. (2)"),
                ("suspended mass (derived)" if layer.suspended_mass is None else
                 "suspended mass", "m_p", show(design.suspended_masses[k - 1], "mass"),
                 "units inside"),
                ("strain gain (derived)", "g", f"{layer.strain_gain:.4g}",
                 "(l_a/l_b) cot θ0, eq. (1)"),
            ]
        else:
            rows.append(("unit stiffness (derived)", "k", show(layer.stiffness, "stiffness"),
                         "blocked force / free displacement"))
        rows.append(("unit mass (derived)", "", show(design.unit_masses[k - 1], "mass"),
                     "one unit of this layer"))
        tables.append(Table(f"layer{k}", cols, tuple(rows)))
    tables.append(Table("chain", cols, tuple(_rows(design.chain, "chain.") + [
        ("total mass (derived)", "", show(design.mass, "mass"), "the whole chain")])))
    return tables


def statics_tables(result: StaticsResult) -> list[Table]:
    """Per-layer and whole-actuator statics."""
    from cellact.statics.performance import MUSCLE  # already loaded: it made ``result``

    layer_rows = []
    for s in result.layers:
        layer_rows.append((
            f"layer{s.index}", s.kind,
            f"{s.gain:.4g}" + (" (disp.)" if s.gain_basis == "displacement" else ""),
            show(abs(s.output.ideal), "small_length"),
            show(abs(s.output.kinematic), "small_length"),
            show(abs(s.output.compliant), "small_length"),
            show(s.stiffness, "stiffness"),
            show(s.blocked_force, "force"),
            "—" if s.rotation is None else f"{math.degrees(s.rotation):+.3g} deg",
            "—" if not s.hinge_stress else show(max(s.hinge_stress.values()), "stress"),
        ))
    per_layer = Table(
        "Statics of one unit of each layer", (
            "layer", "kind", "gain g", "ideal", "kinematic", "compliant", "stiffness",
            "blocked force", "link rotation", "hinge stress"),
        tuple(layer_rows),
        note="Strokes are free output displacements of one unit at "
             f"{result.voltage:g} V. The gain is eq. (1)'s strain gain; for a lumped layer, "
             "its displacement gain over the stack.",
    )
    fd = result.free_displacement
    strains = result.effective_strains
    pct = (lambda p: "—") if strains is None else (lambda p: show(getattr(strains, p), "fraction"))
    whole = Table(
        "Whole actuator", ("quantity", "value", "note"),
        (
            ("free displacement, ideal", show(fd.ideal, "length"), f"strain {pct('ideal')}"),
            ("free displacement, kinematic", show(fd.kinematic, "length"),
             f"strain {pct('kinematic')}"),
            ("free displacement, compliant", show(fd.compliant, "length"),
             f"strain {pct('compliant')}; output {result.output_motion}"),
            ("free displacement, compliant (linearised)", show(fd.compliant_linear, "length"),
             f"strain {pct('compliant_linear')}"),
            ("blocked force", show(result.blocked_force, "force"), "linear network"),
            ("output stiffness", show(result.stiffness, "stiffness"), "linear network"),
            ("length along the output axis", show(result.length, "length"), ""),
            ("mass", show(result.mass, "mass"), ""),
            ("gain product Π g", f"{result.gain_product:.4g}", "eq. (1) per layer"),
            ("PZT strain", show(result.pzt_strain, "fraction"), "free, at this voltage"),
        ),
    )
    lo, hi = MUSCLE.energy_density
    slo, shi = MUSCLE.stress
    energy = Table(
        "Work and energy density next to skeletal muscle", ("quantity", "this actuator", "muscle"),
        (
            ("effective strain", show(result.effective_strain, "fraction"),
             show(MUSCLE.strain, "fraction")),
            ("blocked stress", show(result.blocked_stress, "stress"),
             f"{show(slo, 'stress', 2)} – {show(shi, 'stress', 2)}"),
            ("work per stroke ½ F_b δ", show(result.work_per_stroke, "energy"), ""),
            ("energy density per volume", show(result.energy_density, "energy_density"),
             f"{show(lo, 'energy_density', 2)} – {show(hi, 'energy_density', 2)}"),
            ("energy density per mass", show(result.specific_energy, "specific_energy"), ""),
        ),
        note="Work per stroke is the area under the linear force-stroke line, "
             "½ × blocked force × compliant free displacement.",
    )
    return [per_layer, whole, energy]


def paper_statics_table(design: Design, result: StaticsResult) -> Table:
    """The paper's static figures for its prototype next to this design's predictions."""
    fd = result.free_displacement
    top = result.layers[-1]
    theta0 = math.degrees(getattr(design.outermost, "theta0", math.nan))
    theta = theta0 + math.degrees(top.rotation or 0.0)
    mine = {
        "input_stroke": None if top.input is None else abs(top.input.kinematic),
        "free_displacement_designed": fd.compliant_linear,
        "free_displacement_measured": fd.compliant,
        "strain_designed": None if result.effective_strains is None
        else result.effective_strains.compliant_linear,
        "strain_measured": result.effective_strain,
        "blocked_force": result.blocked_force,
        "mass": result.mass,
        "length": result.length,
    }
    why = {
        "free_displacement_designed": (
            f"ideal {show(fd.ideal, 'length')}, kinematic {show(fd.kinematic, 'length')}: the "
            "design figure lies between the small-angle gain and the compliant linear network"),
        "free_displacement_measured": (
            f"compliant with exact trigonometry: the input turns θ from {theta0:.3g}° to "
            f"{theta:.3g}° at full stroke, and the gain falls with θ"),
        "strain_designed": "compliant, linearised",
        "strain_measured": "compliant, exact trigonometry",
        "blocked_force": (
            "the first-layer blocked force is not printed; the file assumes a lossless amplifier "
            "(69 N per unit), an upper bound, so this is an upper bound too"),
        "mass": "4 m_1 + 2 m_2 + 2 m_4 + m_p from Table I",
    }
    rows = []
    for pv in PROTOTYPE_STATICS:
        rows.append((pv.label, show(pv.value, pv.kind), show(mine[pv.key], pv.kind),
                     why.get(pv.key, ""), pv.source))
    return Table("The paper's prototype and this design",
                 ("quantity", "paper", "this model", "what explains the difference", "source"),
                 tuple(rows),
                 note="The comparison is meaningful for the paper's prototype (the default "
                      "design) and its variants.")


def modes_table(result: ModesResult) -> Table:
    """Natural frequencies, effective masses and mode descriptions."""
    rows = tuple((str(m.number), f"{m.frequency_hz:.4g} Hz",
                  "∞" if math.isinf(m.effective_mass) else show(m.effective_mass, "mass"),
                  m.description) for m in result.modes)
    zeros = ", ".join(f"{z:.4g} Hz" for z in result.zeros_hz) or "none"
    return Table(
        f"Modes ({result.formulation} formulation, {result.units} unit(s))",
        ("mode", "frequency", "effective mass at the output", "shape"), rows,
        note=f"{len(result.modes)} of {result.total_modes} modes ({result.method}). "
             f"Zeros of {result.zeros_of}: {zeros}.")


def paper_modes_table(results: dict[str, ModesResult]) -> Table:
    """The prototype's frequencies by each formulation next to the paper's."""
    pm = PROTOTYPE_MODES
    rows = []
    labels = ("first mode", "second mode", "zero of ΔR4/F0")
    theory = (*pm.theory_modes, pm.theory_zero)
    measured = (*pm.measured_modes, pm.measured_zero)
    for i, label in enumerate(labels):
        mine = []
        for r in results.values():
            values = r.natural_frequencies_hz if i < 2 else r.zeros_hz
            k = i if i < 2 else 0
            mine.append(f"{values[k]:.4g} Hz" if len(values) > k else "—")
        rows.append((label, f"{theory[i]:.4g} Hz", f"{measured[i]:.4g} Hz", *mine))
    return Table("The paper's frequencies and this model's",
                 ("", "paper, theory", "paper, measured", *(f"this model, {n}" for n in results)),
                 tuple(rows), note="Paper values from Sec. IV-B. See the text for why they differ.")


def fit_table(result, modal) -> list[Table]:  # noqa: ANN001
    """Fitted parameters with intervals, and frequencies before/after next to the data."""
    from cellact.design.paths import field_at

    rows = []
    for name, x0, v, (lo, hi) in zip(result.names, result.initial, result.values, result.ci95,
                                     strict=True):
        _, spec = field_at(result.design, name)
        kind = spec.kind

        def fmt(x: float, kind: str | None = kind) -> str:
            return f"{x:.5g}" if kind is None else show(x, kind, 5)

        rows.append((name, fmt(x0), fmt(v), f"{fmt(lo)} – {fmt(hi)}"))
    params = Table("Fitted parameters", ("parameter", "start", "fitted", "95 % interval"),
                   tuple(rows),
                   note=f"weighted residual (rms) {result.residual_rms:.3g}; "
                        f"{result.evaluations} model evaluations in {result.seconds:.2g} s. "
                        "Correlation: " + "; ".join(
                            f"{a}–{b} {result.correlation[i, j]:+.2f}"
                            for i, a in enumerate(result.names)
                            for j, b in enumerate(result.names) if j > i))
    n = max(len(result.natural_frequencies_after_hz), len(modal.natural_frequencies_hz))

    def col(values, k, fmt="{:.4g} Hz"):  # noqa: ANN001, ANN202
        return fmt.format(values[k]) if k < len(values) else "—"

    freq_rows = tuple((str(k + 1), col(result.natural_frequencies_before_hz, k),
                       col(result.natural_frequencies_after_hz, k),
                       col(modal.natural_frequencies_hz, k),
                       col(modal.damping_ratios, k, "{:.3g}"),
                       col(result.measured_peaks_hz, k)) for k in range(n))
    freqs = Table("Natural frequencies", ("mode", "design", "fitted model", "modal fit",
                                          "modal damping", "measured peaks"), freq_rows,
                  note="Zeros by the modal fit: "
                       + (", ".join(f"{z:.4g} Hz" for z in modal.zeros_hz) or "none"))
    return [params, freqs]
