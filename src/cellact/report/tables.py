"""Tables in the units people read, shared by the command line and the HTML report."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from cellact.design.fields import specs
from cellact.design.rhombus import RhombusLayer
from cellact.paper import PROTOTYPE_MODES, PROTOTYPE_STATICS
from cellact.units import format_number, format_quantity

if TYPE_CHECKING:  # for the annotations only: analysis.modes imports SciPy
    from cellact.analysis.modes import ModesResult
    from cellact.design.chain import Design
    from cellact.statics.performance import StaticsResult

__all__ = ["Table", "show", "hz", "agreement", "design_tables", "statics_tables",
           "paper_statics_tables", "modes_table", "paper_modes_table", "compensator_factors",
           "compensator_table", "fit_table"]


@dataclass(frozen=True)
class Table:
    """A titled table of text cells."""

    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""
    key: str = field(default="")


def show(value: float | None, kind: str, digits: int = 4) -> str:
    """A value in its display unit, by the one number formatter
    (:func:`cellact.units.format_number`: significant digits, SI prefixes); fractions as
    percent; ``"number"`` a plain number; ``None`` and NaN as a dash."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if kind == "fraction":
        return format_number(100 * value, digits, "%")
    if kind == "count":
        return str(value)
    if kind == "number":
        return format_number(value, digits)
    return format_quantity(value, kind, digits, prefix=True)


def hz(value: float | None, digits: int = 4) -> str:
    """A frequency in Hz (or kHz, mHz) by the one formatter."""
    return show(value, "frequency", digits)


def agreement(model: float | None, paper: float) -> str:
    """How a model's value stands to the paper's, computed, to be followed by the paper's
    value: ``"the same as"``, ``"within 0.03 % of"``, ``"12 % above"``, ``"5.6 times"``; a
    dash when there is no model value."""
    if model is None or not math.isfinite(model) or paper == 0:
        return "—"
    ratio = model / paper
    rel = ratio - 1
    if abs(rel) < 5e-5:
        return "the same as"
    if abs(rel) < 0.01:
        return f"within {format_number(abs(rel) * 100, 1, '%')} of"
    if ratio >= 2 or ratio <= 0.5:
        return f"{format_number(ratio, 2)} times"
    return f"{format_number(abs(rel) * 100, 2, '%')} {'above' if rel > 0 else 'below'}"


def _rows(obj: Any, prefix: str, keys: bool) -> list[tuple[str, ...]]:
    """One row per field: (file key,) quantity, symbol, value, given or default."""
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
        if spec.kind is not None and isinstance(value, tuple):
            text = ", ".join(show(v, spec.kind, 6) for v in value)
        elif spec.kind is not None:
            text = show(value, spec.kind, 6)
        elif isinstance(value, float):
            text = format_number(value, 6)
        else:
            text = str(value)
        if name == "output" and text.startswith("load_"):
            text = f"load mass {text[5:]}" + (" (the wing)" if text == "load_1" else "")
        rows.append(_row(f"{prefix}{name}", spec.doc if keys else _words(spec.doc),
                         spec.symbol, text, "given", keys))
    for name, value in parts:
        rows += _rows(value, f"{prefix}{name}.", keys)
    return rows


def _words(doc: str) -> str:
    """A field's documentation without the file-format hints (defaults, alternatives)."""
    doc = re.sub(r"\s*\((?:[^()]*;\s*)?(?:default|optional|or give|e\.g\.)[^()]*\)", "", doc)
    doc = re.sub(r":[^:]*\b[a-z]+_[A-Za-z0-9]+\b[^:]*$", "", doc)  # file words: load_J
    return re.sub(r",?\s*e\.g\..*$", "", doc)


def _row(key: str, meaning: str, symbol: str, value: str, how: str,
         keys: bool) -> tuple[str, ...]:
    return (key, meaning, symbol, value, how) if keys else (meaning, symbol, value, how)


def design_tables(design: Design, keys: bool = True) -> list[Table]:
    """The resolved design: one table per part (stack, each layer, chain, drive, damping,
    load, servo), each value marked as given in the file or derived.

    ``keys`` adds a first column with the design file's key of each value (the command
    line's ``--set`` names); the report shows the quantities by their words and symbols.
    """
    cols = (("key",) if keys else ()) + ("quantity", "symbol", "value", "")
    stack = design.stack

    def row(key: str, meaning: str, symbol: str, value: str, how: str = "derived"
            ) -> tuple[str, ...]:
        return _row(key, meaning, symbol, value, how, keys)

    tables = [Table("The PZT stack", cols, tuple(_rows(stack, "stack.", keys) + [
        row("", "stack stiffness: blocked force / free displacement", "k_pzt",
            show(stack.stiffness, "stiffness")),
        row("", "displacement per volt, N_film d33 = free displacement / V_max", "β",
            show(stack.displacement_per_volt, "displacement_per_volt")),
    ]))]
    lumped = _lumped(design)
    for k, layer in enumerate(design.layers, start=1):
        rows = [row(f"layer{k}.kind", "kind of unit", "", layer.kind, "given"),
                *_rows(layer, f"layer{k}.", keys)]
        if isinstance(layer, RhombusLayer):
            rows += [
                row("", "apex hinge stiffness, E b t_f³ / (12 L_f), eq. (2)", "k_a",
                    show(layer.k_a, "torsional_stiffness")),
                row("", "corner hinge stiffness, eq. (2)", "k_c",
                    show(layer.k_c, "torsional_stiffness")),
                row("", "suspended mass: the units inside", "m_p",
                    show(design.suspended_masses[k - 1], "mass"),
                    "given" if layer.suspended_mass is not None else "derived"),
                row("", "strain gain, (l_a/l_b) cot θ0, eq. (1)", "g",
                    show(layer.strain_gain, "number")),
            ]
            if k == design.depth and lumped is not None:
                for name, symbol, kind in (("k_x", "k_x", "stiffness"),
                                           ("k_y", "k_y", "stiffness")):
                    if getattr(layer, name) is None:
                        axis = "horizontal" if name == "k_x" else "vertical"
                        rows.append(row("", f"lumped {axis}"
                                        " stiffness of the units inside, at each corner "
                                        "(Fig. 4b)", symbol,
                                        show(getattr(lumped, name), kind)))
                    else:
                        rows.append(row("", f"{symbol} as the stiffness network of the layers "
                                        "inside gives it", symbol,
                                        show(getattr(lumped, f"derived_{name}"), kind),
                                        "derived, not used"))
        else:
            rows.append(row("", "unit stiffness: blocked force / free displacement", "k",
                            show(layer.stiffness, "stiffness")))
        rows.append(row("", "mass of one unit of this layer", "",
                        show(design.unit_masses[k - 1], "mass")))
        tables.append(Table(f"Layer {k}" + (" (innermost)" if k == 1 else "")
                            + (" (outermost)" if k == design.depth and k > 1 else ""),
                            cols, tuple(rows)))
    tables.append(Table("The chain", cols, tuple(_rows(design.chain, "chain.", keys) + [
        row("", "total mass of the chain", "", show(design.mass, "mass"))])))
    drive_rows = _rows(design.drive, "drive.", keys)
    if lumped is not None:
        if design.drive.force_per_volt is None:
            drive_rows.append(row("", "force source f0 per volt at each corner: k_x δ_in / "
                                  "(2 V_max), so that the dynamic DC stroke is the statics "
                                  "stroke", "f0/V", show(lumped.force_per_volt, "force_per_volt")))
        else:
            drive_rows.append(row("", "f0/V as the stiffness network gives it", "f0/V",
                                  show(lumped.derived_force_per_volt, "force_per_volt"),
                                  "derived, not used"))
    tables.append(Table("The drive", cols, tuple(drive_rows)))
    tables.append(Table("Damping", cols, tuple(_damping_rows(design, keys))))
    if design.load is not None:
        tables.append(Table(f"The load: {_LOAD_WORDS.get(design.load.kind, design.load.kind)}",
                            cols, tuple(_rows(design.load, "load.", keys))))
    if design.servo is not None:
        from cellact.analysis.servo import format_compensator
        from cellact.design.compensator import parse_compensator
        from cellact.design.servo import Servo

        servo_rows = _rows(design.servo, "servo.", keys)
        if not keys:  # the report shows C(s) factored; the text as written is in the file
            servo_rows = [r for r in servo_rows if r[0] != _words(specs(Servo)["compensator"].doc)]
        servo_rows.append(row("", "the compensator, factored", "C(s)",
                              format_compensator(parse_compensator(design.servo.compensator))))
        tables.append(Table("The servo", cols, tuple(servo_rows)))
    return tables


_LOAD_WORDS = {"flapping_wing": "the flapping wing of Sec. V-A", "mass": "a rigid mass",
               "spring": "a spring to ground", "chain": "masses on springs"}

#: The fields each damping model reads.
_DAMPING_FIELDS = {"modal": ("ratio",), "rayleigh": ("alpha", "beta"),
                   "viscous": ("hinge", "suspension"), "none": ()}


def _damping_rows(design: Design, keys: bool) -> list[tuple[str, ...]]:
    damping = design.damping
    used = ("model", *_DAMPING_FIELDS.get(damping.model, ()))
    rows = []
    for r in _rows(damping, "damping.", True):
        if r[0].split(".")[-1] in used:
            rows.append(r if keys else r[1:])
    return rows


def _lumped(design: Design) -> Any:
    """The outermost rhombus' k_x, k_y, f0/V in use and derived; ``None`` when the
    outermost layer is lumped."""
    if not isinstance(design.outermost, RhombusLayer):
        return None
    from cellact.statics.lumped import lumped_elements

    return lumped_elements(design)


def compensator_factors(c: Any) -> tuple[float, int, list[tuple[float, float, int]],
                                          list[tuple[float, float, int]]]:
    """A compensator in Bode form for a table: gain k, integrators n (differentiators when
    negative), and the zeros and poles grouped as (ω in rad/s, damping ratio ζ,
    multiplicity), from :func:`cellact.analysis.servo.factor_compensator`:

    C(s) = k Π (1 + 2ζ s/ω + s²/ω²) (or (1 ± s/ω) for a real root, ζ = ±1) / (sⁿ Π ...).
    """
    from cellact.analysis.servo import factor_compensator

    fc = factor_compensator(c)
    return fc.gain, fc.integrators, _group(fc.zeros), _group(fc.poles)


def _group(roots: Any) -> list[tuple[float, float, int]]:
    """Roots as (ω, ζ, multiplicity): a complex pair once, equal roots together."""
    out: list[list[float]] = []
    for r in sorted(roots, key=lambda r: (abs(r), r.imag)):
        if r.imag < -1e-4 * abs(r):
            continue  # the pair's upper root stands for it
        w = float(abs(r))
        zeta = 1.0 if abs(r.imag) <= 1e-4 * abs(r) else float(-r.real / abs(r))
        if abs(r.imag) <= 1e-4 * abs(r):
            zeta = 1.0 if r.real < 0 else -1.0
        for g in out:
            if abs(g[0] - w) <= 1e-4 * w and abs(g[1] - zeta) <= 1e-3:
                g[2] += 1
                break
        else:
            out.append([w, zeta, 1])
    return [(w, z, int(m)) for w, z, m in out]


def compensator_table(c: Any, title: str) -> Table:
    """The gain, zeros and poles of C(s), in Hz and rad/s, with damping ratios."""
    from cellact.analysis.servo import format_compensator

    gain, n, zeros, poles = compensator_factors(c)
    rows: list[tuple[str, ...]] = [("gain k (Bode form)", format_number(gain, 4), "", "", "")]
    if n:
        rows.append(("integrators" if n > 0 else "differentiators", str(abs(n)),
                     "0 Hz", "0 rad/s", ""))
    for label, roots in (("zero", zeros), ("pole", poles)):
        for w, zeta, m in roots:
            rows.append((label + (f" (×{m})" if m > 1 else ""),
                         "real" if abs(zeta) == 1.0 else "complex pair",
                         hz(w / (2 * math.pi)), format_number(w, 4, "rad/s"),
                         "—" if abs(zeta) == 1.0 else format_number(zeta, 3)))
    return Table(title, ("factor", "", "frequency", "ω", "damping ratio ζ"), tuple(rows),
                 note=format_compensator(c))


def statics_tables(result: StaticsResult) -> list[Table]:
    """Per-layer and whole-actuator statics."""
    from cellact.statics.performance import MUSCLE  # already loaded: it made ``result``

    layer_rows = []
    for s in result.layers:
        layer_rows.append((
            f"layer{s.index}", s.kind,
            show(s.gain, "number") + (" (disp.)" if s.gain_basis == "displacement" else ""),
            show(abs(s.output.ideal), "small_length"),
            show(abs(s.output.kinematic), "small_length"),
            show(abs(s.output.compliant), "small_length"),
            show(s.stiffness, "stiffness"),
            show(s.blocked_force, "force"),
            "—" if s.rotation is None else show(s.rotation, "angle", 3),
            "—" if not s.hinge_stress else show(max(s.hinge_stress.values()), "stress"),
        ))
    per_layer = Table(
        "Statics of one unit of each layer", (
            "layer", "kind", "gain g", "ideal", "kinematic", "compliant", "stiffness",
            "blocked force", "link rotation", "hinge stress"),
        tuple(layer_rows),
        note="Strokes are free output displacements of one unit at "
             f"{show(result.voltage, 'voltage')}. The gain is eq. (1)'s strain gain; for a "
             "lumped layer, its displacement gain over the stack.",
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
            ("gain product Π g", show(result.gain_product, "number"), "eq. (1) per layer"),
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


def paper_statics_tables(design: Design, result: StaticsResult) -> list[Table]:
    """The paper's static figures for its prototype next to this design's predictions: a
    table only when the design is a model of that prototype (``reference =
    "paper-prototype"``), else none."""
    if design.reference != "paper-prototype":
        return []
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
    inner = result.layers[0]
    why = {
        "free_displacement_designed": (
            f"this model's compliant linear network; ideal {show(fd.ideal, 'length')}, "
            f"kinematic {show(fd.kinematic, 'length')}"),
        "free_displacement_measured": (
            "compliant with exact trigonometry: the input turns θ from "
            f"{show(theta0, 'number', 3)}° to {show(theta, 'number', 3)}° at full stroke, and "
            "the gain falls with θ"),
        "strain_designed": "compliant, linearised",
        "strain_measured": "compliant, exact trigonometry",
        "blocked_force": (
            "the first-layer blocked force is not printed; the file takes "
            f"{show(inner.blocked_force, 'force')} per unit (a lossless amplifier), an upper "
            "bound, so this is an upper bound too"),
        "mass": "4 m_1 + 2 m_2 + 2 m_4 + m_p from Table I",
    }
    rows = []
    for pv in PROTOTYPE_STATICS:
        rows.append((pv.label, show(pv.value, pv.kind), show(mine[pv.key], pv.kind),
                     f"{agreement(mine[pv.key], pv.value)} the paper", why.get(pv.key, ""),
                     pv.source))
    return [Table("The paper's prototype and this model",
                  ("quantity", "paper", "this model", "this model against the paper",
                   "what explains the difference", "source"), tuple(rows))]


def modes_table(result: ModesResult) -> Table:
    """Natural frequencies, effective masses and mode descriptions."""
    rows = tuple((str(m.number), hz(m.frequency_hz),
                  "∞" if math.isinf(m.effective_mass) else show(m.effective_mass, "mass"),
                  m.description) for m in result.modes)
    zeros = ", ".join(hz(z) for z in result.zeros_hz) or "none"
    return Table(
        f"Modes by the {result.formulation} formulation, {result.units} unit(s)",
        ("mode", "frequency", "effective mass at the output", "shape"), rows,
        note=f"{len(result.modes)} of {result.total_modes} modes ({result.method}). "
             f"Zeros of {_words_of_output(result.zeros_of)}: {zeros}.")


def _words_of_output(text: str) -> str:
    return text.replace("ΔR4/F0", "Δr4/f0").replace("load_1", "the wing")


def paper_modes_table(results: dict[str, ModesResult]) -> Table:
    """The prototype's frequencies by each formulation next to the paper's, with how far
    each is from the paper's theory, computed."""
    pm = PROTOTYPE_MODES
    rows = []
    labels = ("first mode", "second mode", "zero of Δr4/f0")
    theory = (*pm.theory_modes, pm.theory_zero)
    measured = (*pm.measured_modes, pm.measured_zero)
    for i, label in enumerate(labels):
        mine = []
        for r in results.values():
            values = r.natural_frequencies_hz if i < 2 else r.zeros_hz
            k = i if i < 2 else 0
            mine.append(f"{hz(values[k])} ({agreement(values[k], theory[i])} the theory)"
                        if len(values) > k else "—")
        rows.append((label, hz(theory[i]), hz(measured[i]), *mine))
    return Table("The paper's frequencies and this model's",
                 ("", "paper, theory", "paper, measured",
                  *(f"this model, {n} formulation" for n in results)),
                 tuple(rows), note=f"Paper values from {pm.source}.")


def records_table(records) -> Table:  # noqa: ANN001
    """Which file, columns, units and estimate each fitted FRF came from."""
    keys: list[str] = []
    for r in records:
        keys += [k for k in r.provenance if k not in keys]
    return Table("Data used", ("", *(f"record {i + 1}" for i in range(len(records)))),
                 tuple((k, *(str(r.provenance.get(k, "—")) for r in records)) for k in keys))


def fit_table(result, modal) -> list[Table]:  # noqa: ANN001
    """Fitted parameters with intervals, and frequencies before/after next to the data."""
    from cellact.design.paths import field_at

    rows: list[tuple[str, ...]] = []
    for name, x0, v, (lo, hi) in zip(result.names, result.initial, result.values, result.ci95,
                                     strict=True):
        _, spec = field_at(result.design, name)
        kind = spec.kind

        def fmt(x: float, kind: str | None = kind) -> str:
            return format_number(x, 5) if kind is None else show(x, kind, 5)

        boot = "—" if result.bootstrap_ci95 is None else "{} – {}".format(
            *map(fmt, result.bootstrap_ci95[len(rows)]))
        rows.append((name, fmt(x0), fmt(v), f"{fmt(lo)} – {fmt(hi)}", boot))
    params = Table("Fitted parameters", ("parameter", "start", "fitted", "95 % interval "
                                         "(Jacobian)", "95 % interval (bootstrap)"),
                   tuple(rows),
                   note=f"weighted residual (rms) {format_number(result.residual_rms, 3)}; "
                        f"{result.evaluations} model evaluations"
                        + (f"; bootstrap over the Welch segments, {result.bootstrap_samples} "
                           "resamples" if result.bootstrap_samples else "") + ". "
                        "Correlation: " + "; ".join(
                            f"{a}–{b} {format_number(result.correlation[i, j], 2)}"
                            for i, a in enumerate(result.names)
                            for j, b in enumerate(result.names) if j > i))
    n = max(len(result.natural_frequencies_after_hz), len(modal.natural_frequencies_hz))

    def col(values, k, kind="frequency"):  # noqa: ANN001, ANN202
        return show(values[k], kind) if k < len(values) else "—"

    freq_rows = tuple((str(k + 1), col(result.natural_frequencies_before_hz, k),
                       col(result.natural_frequencies_after_hz, k),
                       col(modal.natural_frequencies_hz, k),
                       col(modal.damping_ratios, k, "number"),
                       col(result.measured_peaks_hz, k)) for k in range(n))
    freqs = Table("Natural frequencies", ("mode", "design", "fitted model", "modal fit",
                                          "modal damping", "measured peaks"), freq_rows,
                  note="Zeros by the modal fit: "
                       + (", ".join(hz(z) for z in modal.zeros_hz) or "none"))
    return [params, freqs]
