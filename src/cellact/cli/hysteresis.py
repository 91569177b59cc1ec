"""The command that identifies a stack's hysteresis: ``fit-hysteresis`` (docs/hysteresis.md).

A loop is a CSV of two columns with their units in the header (``voltage [V]``,
``displacement [um]``), read by :func:`cellact.measure.readers.read_loop`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from cellact.cli.app import FileArg, JsonOpt, SetOpt, app
from cellact.cli.common import (
    ForceOpt,
    design_inputs,
    out,
    print_json,
    print_table,
    read_design,
    user_errors,
    warn,
)
from cellact.errors import DataError

__all__ = ["fit_hysteresis_command"]

@app.command("fit-hysteresis")
@user_errors
def fit_hysteresis_command(
    data: Annotated[Path, typer.Argument(help="The loop: a CSV with voltage and displacement "
                                              "columns, units in the header.")],
    design: FileArg = None, set_: SetOpt = None, json: JsonOpt = False,
    thresholds: Annotated[int, typer.Option(help="Number of play operators.")] = 8,
    voltage_column: Annotated[str | None, typer.Option(
        help="Voltage column (default: the one whose name says volt).")] = None,
    displacement_column: Annotated[str | None, typer.Option(
        help="Displacement column (default: the one whose name says disp).")] = None,
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file",
        help="Write the DESIGN with the fitted stack.hysteresis table (a .toml file).")] = None,
    figure: Annotated[Path | None, typer.Option(
        help="Write the loop, fitted and compensated (.png/.svg/.pdf).")] = None,
    force: ForceOpt = False,
) -> None:
    """Identify the stack's Prandtl-Ishlinskii hysteresis from a measured quasi-static loop:
    thresholds, weights, fit residual and hysteresis fraction. The displacement is the
    stack's free displacement; the record should start from rest at 0 V."""
    import dataclasses

    from cellact.analysis.hysteresis_fit import fit_hysteresis
    from cellact.design.file import dumps_design
    from cellact.dynamics.hysteresis import PIOperator
    from cellact.measure.readers import read_loop
    from cellact.outputs import FIGURE_SUFFIXES, Outputs
    from cellact.report.tables import Table

    if not 1 <= thresholds <= 64:
        raise DataError(f"--thresholds {thresholds}: expected 1 to 64 play operators")
    with Outputs([data, *design_inputs(design)], force) as tx:
        design_t = tx.file(output_file, "-o", (".toml",))
        figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
        d = read_design(design, set_)
        v, y = read_loop(data, voltage_column, displacement_column)
        fit = fit_hysteresis(v, y, thresholds, source=str(data))
        stack = d.stack
        h = dataclasses.replace(fit.hysteresis, creep=stack.hysteresis.creep,
                                creep_time=stack.hysteresis.creep_time) \
            if stack.hysteresis is not None else fit.hysteresis
        reach = float(PIOperator.from_hysteresis(h)(np.array([stack.max_voltage]))[0])
        warnings = []
        if abs(reach / stack.free_displacement - 1) > 0.1:
            warnings.append(f"the fitted loading curve reaches {reach * 1e6:.4g} um at "
                            f"{stack.max_voltage:g} V; the design's stack has a free "
                            f"displacement of {stack.free_displacement * 1e6:.4g} um there: "
                            "V_eff will not be V at the maximum")
        if design_t is not None:
            written = dataclasses.replace(d, stack=dataclasses.replace(stack, hysteresis=h))
            tx.write_text(design_t, dumps_design(written))
        if figure_t is not None:
            from cellact.plots.hysteresis import loop_figure

            tx.save_figure(figure_t, loop_figure(v, y, fit.fitted, h,
                                                 stack.displacement_per_volt, fit.offset))
    measured = None if math.isnan(fit.measured_fraction) else fit.measured_fraction
    if json:
        print_json({"thresholds_v": list(h.thresholds), "weights_m_per_v": list(h.weights),
                    "offset_m": fit.offset, "residual_rms_m": fit.residual_rms,
                    "relative_residual": fit.relative_residual, "stroke_m": fit.stroke,
                    "hysteresis_fraction": fit.fraction, "measured_fraction": measured,
                    "samples": len(v), "loading_curve_at_max_voltage_m": reach,
                    "warnings": warnings})
    else:
        rows = tuple((str(i), f"{r:.4g} V", f"{w * 1e9:.4g} nm/V")
                     for i, (r, w) in enumerate(zip(h.thresholds, h.weights, strict=True)))
        print_table(Table(f"Prandtl-Ishlinskii fit of {data.name} ({len(v)} samples)",
                          ("i", "threshold r_i", "weight w_i"), rows))
        out.print(f"residual {fit.residual_rms * 1e9:.4g} nm RMS ({fit.relative_residual:.2%} "
                  f"of the {fit.stroke * 1e6:.4g} um stroke); hysteresis {fit.fraction:.1%} "
                  "of the stroke (largest loop width, fitted model)"
                  + ("" if measured is None else f", {measured:.1%} read from the data"))
        if design_t is not None:
            out.print(f"written {design_t.path}")
    warn(warnings)
