"""The command that identifies a stack's hysteresis: ``fit-hysteresis`` (docs/hysteresis.md).

A loop is a CSV of two columns with their units in the header (``voltage [V]``,
``displacement [um]``), read here by the unit rule of the quantity grammar
(:func:`cellact.units.parse_unit`): the record readers of :mod:`cellact.measure.readers`
need a time column, which a quasi-static loop need not have.
"""

from __future__ import annotations

import csv
import math
import re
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
from cellact.errors import DataError, DesignError

__all__ = ["fit_hysteresis_command", "read_loop"]

_UNIT = re.compile(r"^\s*(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")
_GUESSES = {"voltage": ("volt", "input", "drive"),
            "displacement": ("disp", "stroke", "position", "output")}
_KINDS = {"voltage": ("voltage", "V"), "displacement": ("length", "um")}
#: Largest loop file read, bytes (read row by row: its rows are never all in memory).
MAX_BYTES = 64 * 2**20
#: Most data rows of a loop (a quasi-static loop has a few thousand; the fit's time grows
#: with the samples times the operators: 200,000 x 64 take a few seconds).
MAX_ROWS = 200_000


def _column(headers: list[str], wanted: str | None, role: str, source: str) -> int:
    names = [(_UNIT.match(h).group("name") if _UNIT.match(h) else h).strip().lower()  # type: ignore[union-attr]
             for h in headers]
    if wanted is not None:
        for i, (h, n) in enumerate(zip(headers, names, strict=True)):
            if wanted.strip().lower() in (h.strip().lower(), n):
                return i
        raise DataError(f"{source}: no column {wanted[:60]!r} for the {role}; the columns "
                        f"are {', '.join(repr(h[:40]) for h in headers)}")
    for i, n in enumerate(names):
        if any(g in n for g in _GUESSES[role]):
            return i
    raise DataError(f"{source}: cannot tell which column is the {role}; give "
                    f"--{role}-column (the columns are "
                    f"{', '.join(repr(h[:40]) for h in headers)})")


def read_loop(path: Path, voltage_column: str | None = None,
              displacement_column: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(voltage in V, displacement in m) of a loop CSV; a :class:`DataError` in one line
    for every way the file is unreadable or unusable.

    The file is read row by row (never whole into memory): at most :data:`MAX_BYTES` and
    :data:`MAX_ROWS` data rows, from a regular file only (a pipe or a device would block or
    never end).
    """
    import stat

    from cellact.units import parse_unit

    source = str(path)
    try:
        info = path.stat()
        if not stat.S_ISREG(info.st_mode):
            what = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise DataError(f"{source}: {what}; expected a CSV loop file")
        if info.st_size > MAX_BYTES:
            raise DataError(f"{source}: {info.st_size:,} bytes, larger than "
                            f"{MAX_BYTES // 2**20} MiB; expected a quasi-static loop of a few "
                            "thousand rows")
        with open(path, newline="", encoding="utf-8") as fh:
            return _read_rows(csv.reader(fh), source, voltage_column, displacement_column,
                              parse_unit)
    except UnicodeDecodeError:
        raise DataError(f"{source}: not a UTF-8 text file; expected a CSV loop") from None
    except csv.Error as exc:
        raise DataError(f"{source}: not a readable CSV file ({str(exc)[:80]})") from None
    except OSError as exc:
        raise DataError(f"{source}: cannot read it ({exc.strerror or exc})") from None


def _read_rows(reader, source: str, voltage_column: str | None,  # noqa: ANN001
               displacement_column: str | None,
               parse_unit) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
    """The two columns of a loop from the rows of ``reader``, in SI."""
    import itertools

    header = next(reader, None)
    headers = [h.strip() for h in header] if header is not None else []
    rows = enumerate(reader, start=2)
    first = next(((n, r) for n, r in rows if any(c.strip() for c in r)), None)
    if not any(headers) or first is None:
        raise DataError(f"{source}: expected a header row and data rows, e.g. "
                        "'voltage [V],displacement [um]'")
    idx = {role: _column(headers, wanted, role, source) for role, wanted in
           (("voltage", voltage_column), ("displacement", displacement_column))}
    if idx["voltage"] == idx["displacement"]:
        raise DataError(f"{source}: the column {headers[idx['voltage']][:40]!r} is chosen for "
                        "both the voltage and the displacement")
    factors = {}
    for role, i in idx.items():
        kind, example = _KINDS[role]
        m = _UNIT.match(headers[i])
        if m is None or not m.group("unit").strip():
            raise DataError(f"{source}: the {role} column {headers[i][:40]!r} has no unit; "
                            f"write it in the header, e.g. '{role} [{example}]'")
        try:
            factors[role] = parse_unit(m.group("unit").strip(), kind,
                                       f"{source}: the {role} unit")
        except DesignError as exc:
            raise DataError(str(exc)) from None
    columns: dict[str, list[float]] = {"voltage": [], "displacement": []}
    for line, row in itertools.chain([first], rows):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(headers):
            raise DataError(f"{source}: line {line} has {len(row)} values; the header has "
                            f"{len(headers)} columns")
        if len(columns["voltage"]) >= MAX_ROWS:
            raise DataError(f"{source}: more than {MAX_ROWS:,} data rows; expected a "
                            "quasi-static loop of a few thousand rows (take every n-th sample)")
        for role, i in idx.items():
            try:
                x = float(row[i])
            except ValueError:
                raise DataError(f"{source}: line {line}: {row[i][:40]!r} is not a number "
                                f"(the {role})") from None
            if not math.isfinite(x):
                raise DataError(f"{source}: line {line}: the {role} {row[i][:40]!r} is not a "
                                "finite number")
            columns[role].append(x * factors[role])
    return np.array(columns["voltage"]), np.array(columns["displacement"])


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
