"""Commands of identification: frf (from raw records) and fit (the physical model to data)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from cellact.cli.app import FileArg, JsonOpt, SetOpt, app
from cellact.cli.common import (
    ForceOpt,
    MaxMemoryOpt,
    MaxTimeOpt,
    check_budget,
    check_voltage,
    design_inputs,
    out,
    parse_bounds,
    print_json,
    print_table,
    quantity,
    read_design,
    user_errors,
    warn,
)
from cellact.errors import DataError
from cellact.units import parse_number

DataArg = Annotated[Path, typer.Argument(help="Measured data: .csv, .tdms, .lvm or .uff/.unv.")]
TimeOpt = Annotated[str | None, typer.Option("--time", help="Time column or channel.")]
InputOpt = Annotated[str | None, typer.Option("--input", help="Input (voltage) column.")]
OutputOpt = Annotated[str | None, typer.Option("--output", help="Output (displacement) column.")]
UnitOpt = Annotated[str | None, typer.Option(help="Unit, when the header does not say.")]
InsistOpt = Annotated[bool, typer.Option(
    "--insist", help="Fit a record even when its output travels further from rest than the "
                     "design can before it is flat (snap-through), which is refused otherwise.")]


def _record_options(time, input, output, time_unit, input_unit, output_unit):  # noqa: ANN001, ANN202
    from cellact.measure.readers import Columns

    return Columns(time, input, output, time_unit, input_unit, output_unit)


def load_frf(data: Path, columns, fmin: str, fmax: str | None, segment: str | None,  # noqa: ANN001
             window: str, overlap: float, estimator: str,
             max_memory: str | None = None, max_time: str = "1 h",
             design=None, insist: bool = False):  # noqa: ANN001, ANN201
    """The FRF of a data file: read from a UFF FRF or a CSV written by ``frf -o``, or
    estimated from a time record (its size checked against ``max_memory`` first). With a
    ``design``, a time record that the linear model cannot describe (snap-through,
    :func:`cellact.analysis.record_checks.check_linear_record`) is refused unless
    ``insist``."""
    from cellact.measure.frf import estimate_frf, welch_segment
    from cellact.measure.readers import read_record
    from cellact.measure.records import FRFRecord

    try:  # a FIFO, a device or a name too long is left to read_record, which refuses it
        regular = data.is_file()
    except (OSError, ValueError):
        regular = False
    if regular and data.suffix.lower() == ".csv" and _is_frf_csv(data):
        return _read_frf_csv(data)
    if regular and data.suffix.lower() == ".nc":
        return _read_frf_netcdf(data)
    record = read_record(data, columns)
    if isinstance(record, FRFRecord):
        return record
    if design is not None and not insist:
        from cellact.analysis.record_checks import check_linear_record

        check_linear_record(design, record)
    low = quantity(fmin, "frequency", "--fmin")
    seg = None if segment is None else quantity(segment, "time", "--segment")
    if max_memory is not None:
        from cellact.analysis.budget import frf_estimate

        n = len(record.time)
        fs = (n - 1) / record.duration if record.duration > 0 else 1.0
        seconds = seg if seg is not None else welch_segment(record.duration, low, overlap) \
            if low > 0 else record.duration
        check_budget(frf_estimate(n, int(min(n, max(16, round(seconds * fs))))), max_memory,
                     max_time)
    return estimate_frf(record, low, None if fmax is None else quantity(fmax, "frequency",
                                                                        "--fmax"),
                        seg, window, overlap, estimator)


#: The header ``frf -o out.csv`` writes (and ``fit`` reads back).
FRF_HEADER = ["frequency_hz", "real", "imag", "magnitude", "phase_deg", "coherence"]


def _is_frf_csv(path: Path) -> bool:
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            first = fh.readline(4096)
    except (OSError, UnicodeDecodeError):
        return False
    return [c.strip() for c in first.strip().split(",")][:3] == FRF_HEADER[:3]


def _frf_record(source: str, freqs, h, coherence, unit: str, estimator: str):  # noqa: ANN001, ANN202
    from cellact.measure.records import FRFRecord

    f = np.asarray(freqs, dtype=float)
    if f.ndim != 1 or len(f) < 4 or not np.all(np.isfinite(f)) or np.any(np.diff(f) <= 0) \
            or f[0] <= 0:
        raise DataError(f"{source}: expected at least 4 increasing positive frequencies")
    h = np.asarray(h, dtype=complex)
    if not np.all(np.isfinite(h)):
        raise DataError(f"{source}: the response has NaN or infinite values")
    if not np.all(np.abs(h) > 0):
        raise DataError(f"{source}: the response is zero at {int(np.sum(np.abs(h) == 0))} "
                        "frequencies; expected a measured (non-zero) response")
    coh = None
    if coherence is not None:
        c = np.asarray(coherence, dtype=float)
        coh = None if np.all(np.isnan(c)) else c
    return FRFRecord(frequency_hz=f, response=h, source=source, coherence=coh,
                     estimator=estimator, unit=unit,
                     provenance={"file": source, "format": "an FRF, as read"})


def _read_frf_csv(path: Path):  # noqa: ANN202
    """An FRF written by ``frf -o out.csv``: frequency_hz, real, imag (, ..., coherence)."""
    try:
        data = np.genfromtxt(path, delimiter=",", skip_header=1, dtype=float)
    except (OSError, ValueError) as exc:
        raise DataError(f"{path}: cannot read it as an FRF CSV ({exc})") from None
    if data.ndim != 2 or data.shape[1] < 3:
        raise DataError(f"{path}: expected rows of {', '.join(FRF_HEADER)}")
    coherence = data[:, 5] if data.shape[1] > 5 else None
    return _frf_record(str(path), data[:, 0], data[:, 1] + 1j * data[:, 2], coherence,
                       "m/V", "H1")


def _read_frf_netcdf(path: Path):  # noqa: ANN202
    """An FRF written by ``frf -o out.nc`` (variables real, imag, coherence)."""
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="scipy") as ds:
            if "real" not in ds or "imag" not in ds or "frequency" not in ds.coords:
                raise DataError(f"{path}: not an FRF written by cellact frf (expected the "
                                "variables real and imag over frequency)")
            coh = ds["coherence"].values if "coherence" in ds else None
            return _frf_record(str(path), ds["frequency"].values,
                               ds["real"].values + 1j * ds["imag"].values, coh,
                               str(ds["real"].attrs.get("units", "m/V")),
                               str(ds.attrs.get("estimator", "H1")))
    except (OSError, ValueError, TypeError) as exc:
        raise DataError(f"{path}: cannot read it as an FRF ({str(exc).splitlines()[0]})") \
            from None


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
        "-o", "--output-file", help="Write the FRF (.csv or .nc; either is valid fit input)."
    )] = None,
    figure: Annotated[Path | None, typer.Option(help="Bode and coherence plot.")] = None,
    force: ForceOpt = False, max_memory: MaxMemoryOpt = "2 GiB", max_time: MaxTimeOpt = "1 h",
) -> None:
    """Estimate the frequency response (H1/H2, Welch, coherence) of a raw record."""
    from cellact.analysis.frequency import interpolated_peak
    from cellact.outputs import FIGURE_SUFFIXES, Outputs
    from cellact.plots.identify import frf_figure
    from cellact.report.tables import Table

    with Outputs([data], force) as tx:
        frf_t = tx.file(output_file, "-o", (".csv", ".nc"))
        figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
        columns = _record_options(time, input, output, time_unit, input_unit, output_unit)
        result = load_frf(data, columns, fmin, fmax, segment, window, overlap, estimator,
                          max_memory, max_time)
        if frf_t is not None:
            suffix = frf_t.path.suffix
            tx.write(frf_t, lambda tmp: _write_frf(result, tmp, suffix))
        if figure_t is not None:
            tx.save_figure(figure_t, frf_figure(result))
    coh = result.coherence
    warn(result.warnings)
    print_table(Table(f"FRF of {data.name} ({result.estimator})", ("", "value"), (
        ("band", f"{result.frequency_hz[0]:.4g} Hz to {result.frequency_hz[-1]:.4g} Hz, "
                 f"{len(result.frequency_hz)} lines"),
        ("peak |H|", "{1:.4g} {2} at {0:.4g} Hz".format(
            *interpolated_peak(result.frequency_hz, result.response), result.unit)),
        ("coherence", "—" if coh is None else f"min {np.min(coh):.3f}, mean {np.mean(coh):.3f}"),
        *((k, v) for k, v in result.provenance.items() if k != "band"),
    )))
    if output_file is not None:
        out.print(f"written {output_file}")


def _write_frf(result, tmp: Path, suffix: str) -> None:  # noqa: ANN001
    """The FRF as CSV (:data:`FRF_HEADER`) or NetCDF, written to ``tmp``."""
    if suffix.lower() == ".nc":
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
            w.writerow(FRF_HEADER)
            coh = result.coherence if result.coherence is not None else np.full(
                len(result.frequency_hz), np.nan)
            for f, h, c in zip(result.frequency_hz, result.response, coh, strict=True):
                w.writerow([f"{f:.10g}", f"{h.real:.10g}", f"{h.imag:.10g}", f"{abs(h):.10g}",
                            f"{np.degrees(np.angle(h)):.6f}", f"{c:.6f}"])


@app.command()
@user_errors
def fit(
    design_file: Annotated[str, typer.Argument(help="Design file or built-in design name.")],
    data: Annotated[list[Path], typer.Argument(
        help="Measured data: .csv, .tdms, .lvm or .uff/.unv; several records are fitted "
             "jointly (the fitted values shared, --per-record values each their own).")],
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
    per_record: Annotated[list[str] | None, typer.Option(
        "--per-record", metavar='KEY="V1,V2,..."',
        help='A value of each record, in the order of DATA, e.g. '
             'load.wing_mass="0.22 g,0.45 g,0.9 g". Repeatable.')] = None,
    multistart: Annotated[int, typer.Option(
        help="Points of the Latin hypercube the fit may start from (0: only the design's "
             "values and the measured modes).")] = 8,
    bootstrap: Annotated[int, typer.Option(
        help="Resamples of the Welch segments for the bootstrap intervals (0: none).")] = 200,
    insist: InsistOpt = False,
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file", help="Write the fitted design (a .toml file).")] = None,
    figure: Annotated[Path | None, typer.Option(help="Measured and fitted Bode plots.")] = None,
    force: ForceOpt = False, max_memory: MaxMemoryOpt = "2 GiB", max_time: MaxTimeOpt = "1 h",
) -> None:
    """Fit design parameters to measured data by weighted least squares (Sec. IV-B).

    DATA is a raw record (its FRF estimated first) or an FRF: a UFF FRF, or the .csv/.nc
    that ``cellact frf -o`` writes."""
    from cellact.analysis.fit import FitRecord, fit_model
    from cellact.analysis.modal_fit import modal_fit
    from cellact.design.file import dumps_design
    from cellact.design.paths import resolve_parameter, with_values
    from cellact.outputs import FIGURE_SUFFIXES, Outputs
    from cellact.plots.identify import fit_figure
    from cellact.report.jsonify import fit_json
    from cellact.report.tables import fit_table, records_table

    with Outputs([*design_inputs(design_file), *data], force) as tx:
        design_t = tx.file(output_file, "-o", (".toml",))
        figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
        design = read_design(design_file, set_)
        columns = _record_options(time, input, output, time_unit, input_unit, output_unit)
        names = [resolve_parameter(design, p, "--fit") for p in fit_.split(",") if p.strip()]
        limits = parse_bounds(design, bounds or [], resolve_parameter)
        band_list = [_band(b) for b in bands or []]
        if not 0 <= multistart <= MAX_MULTISTART:
            raise DataError(f"--multistart {multistart}: expected from 0 to {MAX_MULTISTART}")
        own = _per_record(design, per_record or [], len(data))
        records = [FitRecord(load_frf(path, columns, fmin, fmax, segment, "hann", 0.5, "H1",
                                      max_memory, max_time, with_values(design, values),
                                      insist), values)
                   for path, values in zip(data, own, strict=True)]
        if not 0 <= bootstrap <= MAX_BOOTSTRAP:
            raise DataError(f"--bootstrap {bootstrap}: expected from 0 to {MAX_BOOTSTRAP}")
        measured = records[0].frf
        result = fit_model(design, records if len(records) > 1 or own[0] else measured, names,
                           bounds=limits, bands=band_list, use_coherence=coherence,
                           objective=objective, multistart=multistart, bootstrap=bootstrap)
        modal = modal_fit(measured, max(1, len(result.measured_peaks_hz)),
                          weights=None if result.weights is None
                          else np.maximum(result.weights, 1e-3))
        if design_t is not None:
            tx.write_text(design_t, dumps_design(result.design))
        if figure_t is not None:
            tx.save_figure(figure_t, fit_figure(measured, result))
    if json:
        print_json({**fit_json(result, modal),
                    "records": [{"file": str(path), "values": dict(r.values),
                                 "used": dict(r.frf.provenance)}
                                for path, r in zip(data, records, strict=True)]})
    else:
        for table in [records_table([r.frf for r in records]), *fit_table(result, modal)]:
            print_table(table)
        out.print(f"the best of {result.starts} local fits, started from "
                  f"{result.start}" + (f"; {len(result.alternatives)} other minimum(s) fit "
                                       "nearly as well (--json lists them)"
                                       if result.alternatives else ""))
        if output_file is not None:
            out.print(f"written {output_file}")
    warn([w for r in records for w in r.frf.warnings])


#: Most hypercube points ``fit --multistart`` takes.
MAX_MULTISTART = 256
#: Most resamples ``fit --bootstrap`` takes.
MAX_BOOTSTRAP = 100_000


def _per_record(design, items: list[str], count: int) -> list[dict[str, float]]:  # noqa: ANN001
    """``KEY="V1,V2,..."`` options: one value of KEY for each of ``count`` records, SI."""
    from cellact.design.paths import field_at, resolve_parameter

    own: list[dict[str, float]] = [{} for _ in range(count)]
    for item in items:
        name, sep, values = item.partition("=")
        if not sep:
            raise DataError(f"--per-record {item[:60]!r}: expected KEY=\"V1,V2,...\"")
        key = resolve_parameter(design, name.strip(), "--per-record")
        texts = [v.strip() for v in values.strip().strip('"').split(",")]
        if len(texts) != count:
            raise DataError(f"--per-record {key}: {len(texts)} value(s) for {count} record(s); "
                            "give one for each DATA file, in order")
        spec = field_at(design, key)[1]
        for k, text in enumerate(texts):
            own[k][key] = (quantity(text, spec.kind, f"--per-record {key}")
                           if spec.kind is not None else parse_number(text, f"--per-record {key}"))
    return own


def _band(text: str) -> tuple[float, float]:
    """``LOW..HIGH`` with a unit on either end (or none: Hz)."""
    lo, dots, hi = text.strip().strip('"').partition("..")
    if not dots:
        raise DataError(f"--band {text!r}: expected LOW..HIGH, e.g. \"20..80 Hz\"")
    words = hi.split(maxsplit=1)
    unit = words[1] if len(words) > 1 else ""
    if len(words) < 2:
        raise DataError(f"--band {text!r}: the unit is missing; expected LOW..HIGH with a "
                        "unit, e.g. \"20..80 Hz\"")
    low = lo.strip()
    if low and not any(c.isalpha() for c in low):
        low = f"{low} {unit}"
    band = (quantity(low, "frequency", "--band"), quantity(hi, "frequency", "--band"))
    if not 0 < band[0] < band[1]:
        raise DataError(f"--band {text!r}: expected 0 < LOW < HIGH")
    return band


#: Relative 1σ of a measurement given without "± TOLERANCE".
DEFAULT_UNCERTAINTY = 0.05

MeasurementOpt = Annotated[str | None, typer.Option(
    metavar="VALUE[±TOL]",
    help='A measurement and its 1σ uncertainty, e.g. "2.5 mm ± 0.05 mm" or "1.7 N ± 6 %" '
         f"(default ± {100 * DEFAULT_UNCERTAINTY:g} %).")]


@app.command("fit-statics")
@user_errors
def fit_statics(
    file: FileArg = None, set_: SetOpt = None,
    stroke: MeasurementOpt = None, blocked_force: MeasurementOpt = None,
    stiffness: MeasurementOpt = None,
    fit_: Annotated[str, typer.Option(
        "--fit", help="Values to fit (key paths or short names).")]
    = "layer1.blocked_force,layer1.free_displacement",
    voltage: Annotated[str | None, typer.Option(
        help="Drive voltage of the measurements (default: the stack's maximum).")] = None,
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file", help="Write the fitted design (a .toml file).")] = None,
    force: ForceOpt = False, json: JsonOpt = False,
) -> None:
    """Fit assumed design values to a measured free stroke, blocked force or stiffness, with
    95 % intervals from the stated uncertainties (e.g. the 2010 prototype's 2.5 mm, 1.7 N)."""
    from cellact.analysis.static_fit import StaticMeasurement
    from cellact.analysis.static_fit import fit_statics as run
    from cellact.design.file import dumps_design
    from cellact.outputs import Outputs
    from cellact.report.tables import Table, show

    kinds = {"stroke": "length", "blocked_force": "force", "stiffness": "stiffness"}
    given = {"stroke": stroke, "blocked_force": blocked_force, "stiffness": stiffness}
    with Outputs(design_inputs(file), force) as tx:
        design_t = tx.file(output_file, "-o", (".toml",))
        design = read_design(file, set_)
        measurements = [StaticMeasurement(name, *_measurement(text, kinds[name], name))
                        for name, text in given.items() if text is not None]
        if not measurements:
            raise DataError("fit-statics: give at least one of --stroke, --blocked-force, "
                            "--stiffness")
        volts = None if voltage is None else check_voltage(
            design, quantity(voltage, "voltage", "--voltage"), "--voltage")
        result = run(design, measurements, [p for p in fit_.split(",") if p.strip()], volts)
        if design_t is not None:
            tx.write_text(design_t, dumps_design(result.design))
    if json:
        print_json({
            "fitted": {k: {"value": v, "ci95": list(ci), "initial": x0}
                       for k, v, ci, x0 in zip(result.names, result.values, result.ci95,
                                               result.initial, strict=True)},
            "measurements": {m.quantity: {"value": m.value, "sigma": m.sigma,
                                          "before": b, "after": a}
                             for m, b, a in zip(result.measurements, result.before,
                                                result.after, strict=True)},
            "chi2_reduced": result.chi2_reduced})
        return
    from cellact.design.paths import field_at

    rows = []
    for key, value, (lo, hi), x0 in zip(result.names, result.values, result.ci95,
                                        result.initial, strict=True):
        kind = field_at(design, key)[1].kind or "number"
        rows.append((key, show(x0, kind), show(value, kind),
                     f"{show(lo, kind)} to {show(hi, kind)}"))
    print_table(Table("Fitted values", ("value", "start", "fitted", "95 % interval"),
                      tuple(rows)))
    rows = [(m.quantity.replace("_", " "), f"{show(m.value, kinds[m.quantity])} ± "
             f"{show(m.sigma, kinds[m.quantity])}", show(b, kinds[m.quantity]),
             show(a, kinds[m.quantity]))
            for m, b, a in zip(result.measurements, result.before, result.after, strict=True)]
    print_table(Table("Measured and predicted", ("quantity", "measured (1σ)", "before",
                                                 "after"), tuple(rows)))
    if output_file is not None:
        out.print(f"written {output_file}")


def _measurement(text: str, kind: str, name: str) -> tuple[float, float]:
    """``VALUE`` or ``VALUE ± TOL`` (TOL with a unit, or in %), SI; TOL defaults to
    :data:`DEFAULT_UNCERTAINTY` of the value."""
    option = "--" + name.replace("_", "-")
    value_text, sep, tol_text = text.replace("+-", "±").partition("±")
    value = quantity(value_text.strip(), kind, option)
    if not sep:
        return value, DEFAULT_UNCERTAINTY * abs(value)
    tol_text = tol_text.strip()
    if tol_text.endswith("%"):
        return value, abs(value) * parse_number(tol_text[:-1], f"{option} tolerance (%)") / 100
    return value, quantity(tol_text, kind, f"{option} tolerance")
