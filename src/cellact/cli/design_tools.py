"""Commands that explore and change a design: sweep, sample and tune."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated

import typer

from cellact.cli.app import FileArg, JsonOpt, SetOpt, app
from cellact.cli.common import (
    ForceOpt,
    MaxMemoryOpt,
    design_default,
    design_inputs,
    err,
    memory_limit,
    out,
    parse_bounds,
    print_json,
    print_table,
    read_design,
    user_errors,
    warn,
)
from cellact.cli.dynamics import FormulationOpt
from cellact.errors import DesignError

WorkersOpt = Annotated[int | None, typer.Option(
    "--workers", min=1, help="Run on a Dask LocalCluster of N worker processes.")]
SchedulerOpt = Annotated[str | None, typer.Option(
    "--scheduler", metavar="ADDRESS",
    help="Run on the Dask cluster at this scheduler address, e.g. tcp://10.0.0.5:8786 "
         "(a Zarr output must then be on a filesystem the workers share).")]
ChunkOpt = Annotated[int | None, typer.Option(
    "--chunk-size", min=1, help="Least designs per chunk (default 100000).")]


@contextlib.contextmanager
def _chunk_progress(label: str):  # noqa: ANN202
    """A progress bar over the chunks of a run, on stderr."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TextColumn("chunks"),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=err, transient=True,
                  disable=not err.is_terminal) as progress:  # no bar (nor its line) in a pipe
        task = progress.add_task(label, total=None)
        yield lambda done, total: progress.update(task, completed=done, total=total)


def _resolved(design, items: list[str], option: str) -> list[str]:  # noqa: ANN001
    """``KEY=...`` options with short names (``k_x``) replaced by their key paths."""
    from cellact.design.paths import resolve_key

    out = []
    for item in items:
        key, sep, rest = item.partition("=")
        out.append(f"{resolve_key(design, key, option)}={rest}" if sep else item)
    return out


def _keys(items: list[str] | None) -> list[str]:
    return [item.partition("=")[0] for item in items or []]


def _status_rows(summary) -> list[tuple[str, str]]:  # noqa: ANN001
    from cellact.analysis.design_space import STATUS

    rows = [("points", f"{summary.points:,}"), ("usable", f"{summary.usable:,}")]
    rows += [(f"  {name.replace('_', ' ')}", f"{count:,}  ({STATUS[name][1]})")
             for name, count in summary.reasons.items() if count]
    return rows


@app.command()
@user_errors
def sweep(
    file: FileArg = None, set_: SetOpt = None,
    vary: Annotated[list[str] | None, typer.Option(
        "--vary", metavar="KEY=START..STOP:N[:log]",
        help='A value to vary, e.g. --vary layer2.flexure.thickness="0.05 mm..0.2 mm:50". '
             "One to four times: the grid is their product.")] = None,
    modes: Annotated[int, typer.Option(help="Natural frequencies to keep.")] = 4,
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file",
        help="Write the results: .nc (NetCDF) or .zarr (chunk by chunk, for results larger "
             "than memory).")] = None,
    figure: Annotated[Path | None, typer.Option(help="Write a figure (.png or .svg).")] = None,
    workers: WorkersOpt = None, scheduler: SchedulerOpt = None, force: ForceOpt = False,
    chunk_size: ChunkOpt = None, json: JsonOpt = False,
    max_memory: MaxMemoryOpt = "2 GiB",
) -> None:
    """Natural frequencies, stroke, blocked force and hinge stress over a grid of values.

    Points that go flat, yield or have impossible values do not stop the sweep: they are
    flagged in `status` and counted."""
    from cellact.analysis.sweep import MAX_AXES, parse_axis, summarize
    from cellact.analysis.sweep import sweep as run
    from cellact.outputs import FIGURE_SUFFIXES, Outputs
    from cellact.report.tables import Table

    with Outputs(design_inputs(file), force) as tx:
        result_t = tx.store(output_file, "-o")
        figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
        design = read_design(file, set_, design_default(_keys(vary)))
        if not vary or len(vary) > MAX_AXES:
            raise DesignError(f"sweep: {len(vary or [])} --vary options; expected one to "
                              f"{MAX_AXES} --vary KEY=START..STOP:N")
        axes = [parse_axis(design, v) for v in _resolved(design, vary, "--vary")]
        if figure is not None and len(axes) > 2:
            raise DesignError(f"--figure: a sweep of {len(axes)} values has no single figure; "
                              "plot one or two of them (the result file holds all)")
        with _chunk_progress("sweep") as progress:
            ds = run(design, axes, modes, output=None if result_t is None else result_t.temp,
                     workers=workers, scheduler=scheduler, overwrite=False, progress=progress,
                     chunk_size=chunk_size, memory_limit=memory_limit(max_memory))
        summary = summarize(ds)
        if figure_t is not None:
            from cellact.plots.sweep import sweep_figure

            tx.save_figure(figure_t, sweep_figure(ds))
        varied = ds.attrs["varied"]
    if json:
        print_json({"points": summary.points, "usable": summary.usable,
                    "reasons": summary.reasons,
                    "ranges": {k: list(v) for k, v in summary.ranges.items()},
                    "output": None if output_file is None else str(output_file)})
    else:
        from cellact.analysis.design_space import OUTPUTS

        rows = [(name, OUTPUTS[name.split(",")[0]][0], f"{lo:.4g}", f"{hi:.4g}")
                for name, (lo, hi) in summary.ranges.items()]
        print_table(Table(f"{design.name}: {varied} ({summary.points:,} points)",
                          ("output", "unit", "lowest", "highest"), tuple(rows),
                          note="Over the usable points."))
        print_table(Table("Points", ("", "count"), tuple(_status_rows(summary))))
        if output_file is not None:
            out.print(f"written {output_file}")


@app.command()
@user_errors
def sample(
    file: FileArg = None, set_: SetOpt = None,
    vary: Annotated[list[str] | None, typer.Option(
        "--vary", metavar='KEY="NOMINAL ± TOL"',
        help='A value with its tolerance, e.g. --vary layer2.flexure.thickness="0.1 mm ± '
             '0.01 mm" or --vary layer2.k_x="12 N/mm ± 5 %". Repeatable.')] = None,
    distribution: Annotated[str, typer.Option(
        help="normal (the tolerance is 3 standard deviations) or uniform (the limits).")]
    = "normal",
    samples: Annotated[int, typer.Option(
        help="Base samples N (rounded up to a power of 2); N (D + 2) designs are evaluated "
             "for D values.")] = 1024,
    seed: Annotated[int, typer.Option(help="Seed of the scrambled Sobol' sequence.")] = 0,
    band: Annotated[list[str] | None, typer.Option(
        "--band", metavar="modeK=LOW..HIGH",
        help='Count the designs whose mode K leaves a band, e.g. "mode1=28 Hz..36 Hz".')]
    = None,
    modes: Annotated[int, typer.Option(help="Natural frequencies to keep.")] = 2,
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file", help="Write every sampled design: .nc or .zarr.")] = None,
    workers: WorkersOpt = None, scheduler: SchedulerOpt = None, force: ForceOpt = False,
    chunk_size: ChunkOpt = None, json: JsonOpt = False,
    max_memory: MaxMemoryOpt = "2 GiB",
) -> None:
    """Propagate manufacturing tolerances: percentiles of each mode, stroke, force and
    stress, the probability of yield or of a mode leaving a band, and Sobol' indices."""
    from cellact.analysis.sample import parse_band, parse_tolerance
    from cellact.analysis.sample import sample as run
    from cellact.outputs import Outputs
    from cellact.report.tables import Table

    with Outputs(design_inputs(file), force) as tx:
        result_t = tx.store(output_file, "-o")
        design = read_design(file, set_, design_default(_keys(vary)))
        if not vary:
            raise DesignError('sample: give at least one --vary KEY="NOMINAL ± TOL"')
        tolerances = [parse_tolerance(design, v) for v in _resolved(design, vary, "--vary")]
        bands = [parse_band(b) for b in band or []]
        with _chunk_progress("sample") as progress:
            result = run(design, tolerances, distribution, samples, seed, bands, modes,
                         output=None if result_t is None else result_t.temp, workers=workers,
                         scheduler=scheduler, overwrite=False, progress=progress,
                         chunk_size=chunk_size, memory_limit=memory_limit(max_memory))
    if json:
        print_json({"samples": result.samples, "base_samples": result.base_samples,
                    "distribution": result.distribution, "seed": result.seed,
                    "percentiles": result.percentiles, "probabilities": result.probabilities,
                    "sobol": result.sobol, "unusable": result.unusable,
                    "output": None if output_file is None else str(output_file)})
        return
    rows = [(name, *(f"{p[k]:.4g}" for k in ("5", "50", "95")))
            for name, p in result.percentiles.items()]
    print_table(Table(f"{design.name}: {result.samples:,} designs ({result.distribution}, "
                      f"seed {result.seed})", ("output (SI)", "5 %", "50 %", "95 %"),
                      tuple(rows), note="Over the usable designs."))
    prob = [(name, f"{p:.4g}") for name, p in result.probabilities.items()
            if p or name == "unusable" or " outside " in name]
    print_table(Table("Probabilities", ("event", "probability"), tuple(prob)))
    names = [t.key for t in result.tolerances]
    srows = []
    for output, by in result.sobol.items():
        if by is None:
            srows.append((output, *("—" for _ in names)))
        else:
            srows.append((output, *(f"{by[k]['S1']:.3f} / {by[k]['ST']:.3f}" for k in names)))
    print_table(Table("Sobol' indices S1 / ST", ("output", *names), tuple(srows),
                      note="S1: the share of the variance a value causes alone; ST: with "
                           "its interactions. — : undefined (constant or invalid points)."))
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
        "-o", "--output-file", help="Write the tuned design (a .toml file).")] = None,
    force: ForceOpt = False, json: JsonOpt = False,
) -> None:
    """Solve for free values that put modes at target frequencies, within the design's limits.

    Without a FILE, tuning a value of the load (``--free load.wing_mass``) uses the
    flapping wing's design; anything else the paper's prototype."""
    from cellact.analysis.tune import parse_target
    from cellact.analysis.tune import tune as run
    from cellact.design.file import dumps_design
    from cellact.design.paths import field_at, resolve_parameter
    from cellact.outputs import Outputs
    from cellact.report.tables import Table, show

    with Outputs(design_inputs(file), force) as tx:
        design_t = tx.file(output_file, "-o", (".toml",))
        design = read_design(file, set_, design_default(list(free or [])))
        keys = [resolve_parameter(design, k, "--free") for k in free or []]
        limits = parse_bounds(design, bounds or [])
        result = run(design, [parse_target(t) for t in target or []], keys, limits,
                     formulation)
        if design_t is not None:
            tx.write_text(design_t, dumps_design(result.design))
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
