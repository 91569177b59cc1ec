"""Report section: the design, every input with its unit, the derived values, its warnings."""

from __future__ import annotations

import html

from cellact.paper import REFERENCES
from cellact.report.builder import Context, Section, Sub
from cellact.report.jsonify import design_si
from cellact.report.tables import design_tables

TITLE = "Design"

_LOADS = {"flapping_wing": "the flapping-wing test system of Sec. V-A on link 4",
          "mass": "a rigid mass on the output", "spring": "a spring from the output to ground",
          "chain": "a chain of masses on springs from the output"}


def build(context: Context) -> Section:
    """The resolved design: the actuator, its drive and damping, its load and servo."""
    design = context.design
    section = Section("design", TITLE)
    if design.description:
        section.blocks.append(f"<p>{html.escape(design.description)}</p>")
    load = ("no load on the output" if design.load is None
            else _LOADS.get(design.load.kind, design.load.kind))
    reference = (f" It is a model of {html.escape(REFERENCES[design.reference])}."
                 if design.reference in REFERENCES else "")
    section.blocks.append(
        f"<p>{design.depth} layer(s), layer 1 the innermost; a chain of "
        f"{design.chain.units} outermost unit(s) in series; {html.escape(load)}"
        + ("; a servo loop" if design.servo is not None else "") + f".{reference} "
        "Each value is marked <i>given</i> (in the design file, or its default) or "
        "<i>derived</i> (computed from the given ones); the file itself is at the end of "
        "the report.</p>")
    for message in context.statics.warnings:
        section.blocks.append(f"<p class='warn'>warning: {html.escape(message)}</p>")
    tables = {t.title: t for t in design_tables(design, keys=False)}
    actuator = [t for name, t in tables.items() if name.startswith(("The PZT", "Layer"))]
    section.blocks += [Sub("The stack and the layers"), *actuator,
                       Sub("The chain, the drive and the damping"),
                       tables["The chain"], tables["The drive"], tables["Damping"]]
    rest = [t for name, t in tables.items() if name.startswith(("The load", "The servo"))]
    if rest:
        section.blocks += [Sub("The load and the servo" if len(rest) > 1 else
                               "The load" if design.load is not None else "The servo"), *rest]
    section.summary = {**design_si(design), "warnings": list(context.statics.warnings)}
    return section
