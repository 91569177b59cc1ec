"""Commands that explore and change a design: sweep and tune."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from cellact.cli.app import FileArg, JsonOpt, SetOpt, app
from cellact.cli.common import (
    check_new_design_file,
    err,
    out,
    parse_bounds,
    print_json,
    print_table,
    read_design,
    user_errors,
    warn,
)
from cellact.cli.dynamics import FormulationOpt, _check_figure, _save
from cellact.errors import DesignError


@app.command()
@user_errors
def sweep(
    file: FileArg = None, set_: SetOpt = None,
    vary: Annotated[list[str] | None, typer.Option(
        "--vary", metavar="KEY=START..STOP:N[:log]",
        help='A value to vary, e.g. --vary layer2.flexure.thickness="0.05 mm..0.2 mm:50". '
             "Once or twice.")] = None,
    modes: Annotated[int, typer.Option(help="Natural frequencies to keep.")] = 4,
    formulation: FormulationOpt = "derived",
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file", help="Write the results as NetCDF (.nc).")] = None,
    figure: Annotated[Path | None, typer.Option(help="Write a figure (.png or .svg).")] = None,
) -> None:
    """Natural frequencies, stroke, blocked force and hinge stress over a grid of values."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from cellact.analysis.sweep import parse_axis
    from cellact.analysis.sweep import sweep as run
    from cellact.plots.sweep import sweep_figure
    from cellact.report.tables import Table

    design = read_design(file, set_)
    if not vary:
        raise DesignError("sweep: give one or two --vary KEY=START..STOP:N")
    if output_file is not None and output_file.suffix.lower() != ".nc":
        raise DesignError(f"-o {output_file}: expected a .nc (NetCDF) file name")
    if figure is not None:
        _check_figure(figure)
    axes = [parse_axis(design, v) for v in vary]
    with Progress(TextColumn("sweep"), BarColumn(), TimeElapsedColumn(), console=err,
                  transient=True) as progress:
        task = progress.add_task("sweep", total=1.0)
        ds = run(design, axes, modes, formulation,
                 progress=lambda f: progress.update(task, completed=f))
    if output_file is not None:
        tmp = output_file.with_name(f".{output_file.name}.tmp")
        ds.to_netcdf(tmp, engine="scipy")
        tmp.replace(output_file)
    if figure is not None:
        _save(sweep_figure(ds), figure)
    f = ds["natural_frequency"]
    rows = []
    for mode in ds["mode"].values:
        values = f.sel(mode=mode).values
        rows.append((f"mode {mode}", f"{np.nanmin(values):.4g} Hz", f"{np.nanmax(values):.4g} Hz"))
    print_table(Table(f"{design.name}: {ds.attrs['varied']} ({int(np.prod(f.shape[:-1]))} points)",
                      ("", "lowest", "highest"), tuple(rows)))
    if output_file is not None:
        out.print(f"written {output_file}")


@app.command()
@user_errors
def tune(
    file: FileArg = None, set_: SetOpt = None,
    target: Annotated[list[str] | None, typer.Option(
        "--target", metavar="modeK=FREQ", help='A mode at a frequency, e.g. "mode1=30 Hz".')]
    = None,
    free: Annotated[list[str] | None, typer.Option(
        "--free", metavar="KEY", help="A design value the solver may change.")] = None,
    bounds: Annotated[list[str] | None, typer.Option(
        "--bounds", metavar="KEY=LOW..HIGH",
        help='Bounds of a free value, e.g. layer2.flexure.thickness="0.05 mm..0.3 mm".')] = None,
    formulation: FormulationOpt = "derived",
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file", help="Write the tuned design (a new .toml file).")] = None,
    json: JsonOpt = False,
) -> None:
    """Solve for free values that put modes at target frequencies, within the design's limits."""
    from cellact.analysis.tune import parse_target
    from cellact.analysis.tune import tune as run
    from cellact.design.file import save_design
    from cellact.design.paths import field_at
    from cellact.report.tables import Table, show

    design = read_design(file, set_)
    check_new_design_file(output_file)
    limits = parse_bounds(design, bounds or [])
    result = run(design, [parse_target(t) for t in target or []], list(free or []), limits,
                 formulation)
    if output_file is not None:
        save_design(result.design, output_file)
    if json:
        print_json({
            "free": {k: {"initial": a, "value": v, "bounds": list(b)} for k, a, v, b in
                     zip(result.free, result.initial, result.values, result.bounds,
                         strict=True)},
            "targets": [{"mode": t.mode, "target_hz": t.frequency_hz, "achieved_hz": f}
                        for t, f in zip(result.targets, result.achieved_hz, strict=True)],
            "sensitivity_hz_per_si": [list(r) for r in result.sensitivity],
            "evaluations": result.evaluations, "warnings": list(result.warnings),
        })
    else:
        rows = []
        for key, a, v in zip(result.free, result.initial, result.values, strict=True):
            _, spec = field_at(design, key)
            if spec.kind is None:
                rows.append((key, f"{a:.6g}", f"{v:.6g}"))
            else:
                rows.append((key, show(a, spec.kind, 6), show(v, spec.kind, 6)))
        print_table(Table("Tuned values", ("value", "before", "after"), tuple(rows)))
        srows = []
        for t, f, sens in zip(result.targets, result.achieved_hz, result.sensitivity,
                              strict=True):
            per = "; ".join(f"{s * v:+.4g} Hz per 100 % of {k}" for s, v, k in
                            zip(sens, result.values, result.free, strict=True))
            srows.append((f"mode{t.mode}", f"{t.frequency_hz:.4g} Hz", f"{f:.6g} Hz", per))
        print_table(Table("Targets", ("mode", "target", "achieved", "sensitivity d f / d ln p"),
                          tuple(srows), note=f"{result.evaluations} model evaluations."))
        if output_file is not None:
            out.print(f"written {output_file}")
    warn(result.warnings)
