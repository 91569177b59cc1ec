"""The ``cellact`` command line: a thin layer over the library (it computes no physics).

Each command imports the library inside its function, when it runs: typer needs only the
signatures to register the commands, so ``cellact --help`` loads no physics.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from cellact.cli.common import (
    MaxMemoryOpt,
    MaxTimeOpt,
    check_budget,
    check_voltage,
    err,
    out,
    print_json,
    print_table,
    quantity,
    read_design,
    user_errors,
    warn,
)

__all__ = ["app"]

app = typer.Typer(
    name="cellact",
    help="Design and dynamic analysis of cellular PZT muscle actuators.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from cellact import __version__

        print(f"cellact {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: Annotated[bool, typer.Option(
        "--version", callback=_version, is_eager=True,
        help="Print the version and exit.")] = False) -> None:
    """Design and dynamic analysis of cellular PZT muscle actuators."""

FileArg = Annotated[
    str | None,
    typer.Argument(help="Design file (TOML), or a built-in design's name. "
                        "Default: the paper's prototype.", show_default=False),
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", metavar="KEY=VALUE",
                 help='Override a design value, e.g. --set chain.units=3 '
                      '--set layer2.theta0="6 deg". Repeatable.'),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON in SI units.")]


@app.command()
@user_errors
def validate(file: FileArg = None, set_: SetOpt = None, json: JsonOpt = False) -> None:
    """Check a design file and print the resolved design."""
    from cellact.report.jsonify import design_si
    from cellact.report.tables import design_tables
    from cellact.statics.performance import analyze_statics

    design = read_design(file, set_)
    result = analyze_statics(design)
    if json:
        print_json({**design_si(design), "warnings": list(result.warnings)})
    else:
        out.print(f"[bold]{design.name}[/bold]: valid; {design.depth} layer(s), "
                  f"{design.chain.units} unit(s) in the chain")
        for table in design_tables(design):
            print_table(table)
    warn(result.warnings)


@app.command()
@user_errors
def statics(file: FileArg = None, set_: SetOpt = None, json: JsonOpt = False,
            voltage: Annotated[str | None, typer.Option(
                help='Drive voltage, e.g. "100 V" (default: the stack\'s maximum).')] = None,
            ) -> None:
    """Stroke, blocked force, stiffness, stress and energy density through the layers."""
    from cellact.report.jsonify import statics_json
    from cellact.report.tables import paper_statics_tables, statics_tables
    from cellact.statics.performance import analyze_statics

    design = read_design(file, set_)
    volts = None if voltage is None else check_voltage(
        design, quantity(voltage, "voltage", "--voltage"), "--voltage")
    result = analyze_statics(design, volts)
    if json:
        print_json(statics_json(result))
    else:
        for table in [*statics_tables(result), *paper_statics_tables(design, result)]:
            print_table(table)
    warn(result.warnings)


@app.command()
@user_errors
def report(file: FileArg = None, set_: SetOpt = None,
           output: Annotated[Path, typer.Option("-o", "--output",
                                                help="Folder to write the report into.")] = Path(
               "report"),
           data: Annotated[Path | None, typer.Option(
               help="Measured data (.csv, .tdms, .lvm, .uff) to fit the model to.")] = None,
           fit: Annotated[str, typer.Option(help="Parameters to fit to --data.")] = "k_x,k_y",
           time: Annotated[str | None, typer.Option(help="Time column of --data.")] = None,
           input: Annotated[str | None, typer.Option(help="Input column of --data.")] = None,
           data_output: Annotated[str | None, typer.Option(
               "--data-output", help="Output column of --data.")] = None,
           insist: Annotated[bool, typer.Option(
               "--insist", help="Fit --data even when its output travels further from rest "
                                "than the design can before it is flat (snap-through).")]
           = False,
           force: Annotated[bool, typer.Option(
               "--force", help="Write over an earlier report in the folder that was changed "
                               "since (its own files only: a file cellact did not write is "
                               "never replaced or deleted).")] = False,
           max_memory: MaxMemoryOpt = "2 GiB", max_time: MaxTimeOpt = "1 h",
           ) -> None:
    """Write the HTML report, its figures (PNG and SVG) and summary.json.

    An existing folder is replaced only when it holds an earlier report, unchanged (its
    marker file .cellact-report.json lists what cellact wrote there)."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from cellact.analysis.budget import report as estimate
    from cellact.measure.readers import Columns
    from cellact.report.builder import MeasuredData, write_report

    design = read_design(file, set_)
    check_budget(estimate(2 * design.chain.units + (0 if design.load is None else 2)),
                 max_memory, max_time)
    measured = None if data is None else MeasuredData(
        data, Columns(time, input, data_output), tuple(p for p in fit.split(",") if p.strip()),
        insist)
    import shlex
    import sys

    from cellact import designs

    # the file as read, embedded in the report: a path, a built-in design's name, or none
    source = (designs.path(designs.DEFAULT) if file is None else Path(file)
              if Path(file).exists() else designs.path(file) if file in designs.names() else None)
    with Progress(TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(),
                  console=err, transient=True) as progress:
        task = progress.add_task("report", total=None)

        def step(name: str, done: int, total: int) -> None:
            progress.update(task, description=f"report: {name}", completed=done, total=total)

        written = write_report(design, output, source=source, data=measured, progress=step,
                               command=shlex.join(["cellact", *sys.argv[1:]]), force=force)
    out.print(f"report written to {written / 'index.html'}")


from cellact.cli import control_loops as _control_loops  # noqa: E402,F401  (registers commands)
from cellact.cli import design_tools as _design_tools  # noqa: E402,F401  (registers its commands)
from cellact.cli import dynamics as _dynamics  # noqa: E402,F401  (registers its commands)
from cellact.cli import hysteresis as _hysteresis  # noqa: E402,F401  (registers its commands)
from cellact.cli import identify as _identify  # noqa: E402,F401  (registers its commands)
from cellact.cli import transducer as _transducer  # noqa: E402,F401  (registers its commands)
