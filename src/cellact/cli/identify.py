"""Commands of identification: frf (from raw records) and fit (the physical model to data)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from cellact.cli.app import JsonOpt, SetOpt, app
from cellact.cli.common import (
    check_new_design_file,
    out,
    parse_bounds,
    print_json,
    print_table,
    read_design,
    user_errors,
)
from cellact.cli.dynamics import _check_figure, _save, option_quantity
from cellact.errors import DataError, DesignError

DataArg = Annotated[Path, typer.Argument(help="Measured data: .csv, .tdms, .lvm or .uff/.unv.")]
TimeOpt = Annotated[str | None, typer.Option("--time", help="Time column or channel.")]
InputOpt = Annotated[str | None, typer.Option("--input", help="Input (voltage) column.")]
OutputOpt = Annotated[str | None, typer.Option("--output", help="Output (displacement) column.")]
UnitOpt = Annotated[str | None, typer.Option(help="Unit, when the header does not say.")]


def _record_options(time, input, output, time_unit, input_unit, output_unit):  # noqa: ANN001, ANN202
    from cellact.measure.readers import Columns

    return Columns(time, input, output, time_unit, input_unit, output_unit)


def load_frf(data: Path, columns, fmin: str, fmax: str | None, segment: str | None,  # noqa: ANN001
             window: str, overlap: float, estimator: str):  # noqa: ANN201
    """The FRF of a data file: read from a UFF FRF, or estimated from a time record."""
    from cellact.measure.frf import estimate_frf
    from cellact.measure.readers import read_record
    from cellact.measure.records import FRFRecord

    record = read_record(data, columns)
    if isinstance(record, FRFRecord):
        return record
    return estimate_frf(record, option_quantity(fmin, "frequency", "--fmin", "Hz"),
                        None if fmax is None else option_quantity(fmax, "frequency", "--fmax",
                                                                  "Hz"),
                        None if segment is None else option_quantity(segment, "time",
                                                                     "--segment", "s"),
                        window, overlap, estimator)


@app.command()
@user_errors
def frf(
    data: DataArg, time: TimeOpt = None, input: InputOpt = None, output: OutputOpt = None,
    time_unit: UnitOpt = None, input_unit: UnitOpt = None, output_unit: UnitOpt = None,
    fmin: Annotated[str, typer.Option(help="Lowest frequency.")] = "0.3 Hz",
    fmax: Annotated[str | None, typer.Option(help="Highest frequency.")] = None,
    segment: Annotated[str | None, typer.Option(help="Welch segment length.")] = None,
    window: Annotated[str, typer.Option(help="Window (scipy name).")] = "hann",
    overlap: Annotated[float, typer.Option(help="Segment overlap (fraction).")] = 0.5,
    estimator: Annotated[str, typer.Option(help="H1 or H2.")] = "H1",
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file", help="Write the FRF (.csv or .nc).")] = None,
    figure: Annotated[Path | None, typer.Option(help="Bode and coherence plot.")] = None,
) -> None:
    """Estimate the frequency response (H1/H2, Welch, coherence) of a raw record."""
    from cellact.plots.identify import frf_figure
    from cellact.report.tables import Table

    if output_file is not None and output_file.suffix.lower() not in (".csv", ".nc"):
        raise DesignError(f"-o {output_file}: expected a .csv or .nc file name")
    if output_file is not None and output_file.resolve() == data.resolve():
        raise DesignError(f"-o {output_file}: is the data file; it is never overwritten")
    if figure is not None:
        _check_figure(figure)
    columns = _record_options(time, input, output, time_unit, input_unit, output_unit)
    result = load_frf(data, columns, fmin, fmax, segment, window, overlap, estimator)
    if output_file is not None:
        _write_frf(result, output_file)
    if figure is not None:
        _save(frf_figure(result), figure)
    coh = result.coherence
    print_table(Table(f"FRF of {data.name} ({result.estimator})", ("", "value"), (
        ("band", f"{result.frequency_hz[0]:.4g} Hz to {result.frequency_hz[-1]:.4g} Hz, "
                 f"{len(result.frequency_hz)} lines"),
        ("peak |H|", f"{np.max(np.abs(result.response)):.4g} {result.unit} at "
                     f"{result.frequency_hz[np.argmax(np.abs(result.response))]:.4g} Hz"),
        ("coherence", "—" if coh is None else f"min {np.min(coh):.3f}, mean {np.mean(coh):.3f}"),
    )))
    if output_file is not None:
        out.print(f"written {output_file}")


def _write_frf(result, path: Path) -> None:  # noqa: ANN001
    tmp = path.with_name(f".{path.name}.tmp")
    if path.suffix.lower() == ".nc":
        import xarray as xr

        ds = xr.Dataset(
            {"real": ("frequency", result.response.real, {"units": result.unit}),
             "imag": ("frequency", result.response.imag, {"units": result.unit}),
             **({} if result.coherence is None else
                {"coherence": ("frequency", result.coherence, {"units": "1"})})},
            coords={"frequency": ("frequency", result.frequency_hz, {"units": "Hz"})},
            attrs={"source": result.source, "estimator": result.estimator})
        ds.to_netcdf(tmp, engine="scipy")
    else:
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(["frequency_hz", "real", "imag", "magnitude", "phase_deg", "coherence"])
            coh = result.coherence if result.coherence is not None else np.full(
                len(result.frequency_hz), np.nan)
            for f, h, c in zip(result.frequency_hz, result.response, coh, strict=True):
                w.writerow([f"{f:.10g}", f"{h.real:.10g}", f"{h.imag:.10g}", f"{abs(h):.10g}",
                            f"{np.degrees(np.angle(h)):.6f}", f"{c:.6f}"])
    tmp.replace(path)


@app.command()
@user_errors
def fit(
    design_file: Annotated[str, typer.Argument(help="Design file or built-in design name.")],
    data: DataArg,
    fit_: Annotated[str, typer.Option("--fit", help="Parameters, comma separated "
                                                    "(k_x, k_y, damping_ratio, "
                                                    "force_per_volt, or key paths).")]
    = "k_x,k_y",
    set_: SetOpt = None, json: JsonOpt = False,
    time: TimeOpt = None, input: InputOpt = None, output: OutputOpt = None,
    time_unit: UnitOpt = None, input_unit: UnitOpt = None, output_unit: UnitOpt = None,
    fmin: Annotated[str, typer.Option(help="Lowest frequency.")] = "1 Hz",
    fmax: Annotated[str | None, typer.Option(help="Highest frequency.")] = None,
    segment: Annotated[str | None, typer.Option(help="Welch segment length.")] = None,
    bands: Annotated[list[str] | None, typer.Option(
        "--band", help='A weighted band instead of the peaks\' half decades, e.g. "20..80 Hz".')]
    = None,
    coherence: Annotated[bool, typer.Option(help="Weight by the coherence.")] = False,
    bounds: Annotated[list[str] | None, typer.Option(
        "--bounds", metavar="NAME=LOW..HIGH",
        help='Bounds of a fitted value, e.g. k_x="1 N/mm..50 N/mm" (default: /20 to x20).')]
    = None,
    objective: Annotated[str, typer.Option(help="complex or logmag_phase.")] = "complex",
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file", help="Write the fitted design (a new .toml).")] = None,
    figure: Annotated[Path | None, typer.Option(help="Measured and fitted Bode plots.")] = None,
) -> None:
    """Fit design parameters to measured data by weighted least squares (Sec. IV-B)."""
    from cellact.analysis.fit import fit_model
    from cellact.analysis.modal_fit import modal_fit
    from cellact.design.file import save_design
    from cellact.plots.identify import fit_figure
    from cellact.report.jsonify import fit_json
    from cellact.report.tables import fit_table

    design = read_design(design_file, set_)
    check_new_design_file(output_file)
    if figure is not None:
        _check_figure(figure)
    columns = _record_options(time, input, output, time_unit, input_unit, output_unit)
    measured = load_frf(data, columns, fmin, fmax, segment, "hann", 0.5, "H1")
    band_list = [_band(b) for b in bands or []]
    from cellact.analysis.fit import resolve_parameter

    limits = parse_bounds(design, bounds or [], resolve_parameter)
    result = fit_model(design, measured, [p for p in fit_.split(",") if p.strip()],
                       bounds=limits, bands=band_list, use_coherence=coherence,
                       objective=objective)
    modal = modal_fit(measured, max(1, len(result.measured_peaks_hz)),
                      weights=None if result.weights is None else np.maximum(result.weights,
                                                                              1e-3))
    if output_file is not None:
        save_design(result.design, output_file)
    if figure is not None:
        _save(fit_figure(measured, result), figure)
    if json:
        print_json(fit_json(result, modal))
    else:
        for table in fit_table(result, modal):
            print_table(table)
        if output_file is not None:
            out.print(f"written {output_file}")


def _band(text: str) -> tuple[float, float]:
    """``LOW..HIGH`` with a unit on either end (or none: Hz)."""
    lo, dots, hi = text.strip().strip('"').partition("..")
    if not dots:
        raise DataError(f"--band {text!r}: expected LOW..HIGH, e.g. \"20..80 Hz\"")
    words = hi.split(maxsplit=1)
    unit = words[1] if len(words) > 1 else "Hz"
    return (option_quantity(lo, "frequency", "--band", unit),
            option_quantity(hi, "frequency", "--band", "Hz"))
