"""Report section: statics through the layers, drawings, stroke against voltage."""

from __future__ import annotations

import numpy as np

from cellact.design.rhombus import RhombusLayer
from cellact.paper import PROTOTYPE_STATICS
from cellact.plots.rhombus import rhombus_figure
from cellact.plots.statics import stroke_voltage_figure
from cellact.report.builder import Context, Plot, Section, Sub
from cellact.report.jsonify import statics_json
from cellact.report.tables import paper_statics_tables, show, statics_tables
from cellact.statics.performance import stroke_curve

TITLE = "Statics"


def build(context: Context) -> Section:
    """Stroke, force, stiffness, stress and energy; the rhombi drawn; stroke against voltage."""
    design, result = context.design, context.statics
    section = Section("statics", TITLE)
    section.blocks.append(
        "<p>Three predictions of the free displacement: <b>ideal</b> multiplies by cot θ0 per "
        "rhombus (Sec. II); <b>kinematic</b> uses the exact rhombus trigonometry with rigid "
        "links; <b>compliant</b> adds the hinges' bending and axial compliance and the "
        "stiffness of the units inside (energy method, see docs/statics.md). Blocked force "
        "and stiffness come from the linear stiffness network.</p>")
    per_layer, whole, energy = statics_tables(result)
    section.blocks += [Sub("Through the layers"), per_layer, Sub("The whole actuator"), whole,
                       energy]
    paper = paper_statics_tables(design, result)
    if paper:
        section.blocks += [Sub("Against the paper's prototype"), *paper]
    section.blocks.append(Sub("Drawings and stroke against voltage"))
    for stats, layer in zip(result.layers, design.layers, strict=True):
        if isinstance(layer, RhombusLayer) and stats.rotation is not None:
            section.blocks.append(Plot(
                f"rhombus_layer{stats.index}",
                f"Layer {stats.index} at rest and at full stroke (compliant prediction, "
                f"{show(result.voltage, 'voltage')}), to scale.",
                rhombus_figure(layer, stats.rotation, f"layer {stats.index}")))
    volts = np.linspace(0.0, design.stack.max_voltage, 41)
    curve = stroke_curve(design, volts)
    v_max = design.stack.max_voltage
    refs = [] if not paper else [
        (f"paper: {pv.label}", v_max, pv.value) for pv in PROTOTYPE_STATICS
        if pv.key.startswith("free_displacement")]
    section.blocks.append(Plot(
        "stroke_voltage",
        "Free displacement of the chain against voltage by each prediction"
        + ("; the markers are the paper's figures for its prototype at "
           f"{show(v_max, 'voltage')}." if refs else "."),
        stroke_voltage_figure(curve, refs)))
    section.summary = {
        **statics_json(result),
        "stroke_curve": {k: v.tolist() for k, v in curve.items()},
    }
    return section
