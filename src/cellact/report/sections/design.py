"""Report section: the design, its parameters with units, and its warnings."""

from __future__ import annotations

import html

from cellact.report.builder import Context, Section
from cellact.report.jsonify import design_si
from cellact.report.tables import design_tables

TITLE = "Design"


def build(context: Context) -> Section:
    """The resolved design, one table per part."""
    design = context.design
    section = Section("design", TITLE)
    if design.description:
        section.blocks.append(f"<p>{html.escape(design.description)}</p>")
    section.blocks.append(
        f"<p>{design.depth} layer(s); a chain of {design.chain.units} outermost unit(s) in "
        "series. Layer 1 is the innermost.</p>")
    for message in context.statics.warnings:
        section.blocks.append(f"<p class='warn'>warning: {html.escape(message)}</p>")
    section.blocks += design_tables(design)
    section.summary = {**design_si(design), "warnings": list(context.statics.warnings)}
    return section
