"""Commands of the dynamics: modes, bode, simulate."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from cellact.cli.app import FileArg, JsonOpt, SetOpt, app
from cellact.cli.common import (
    err,
    out,
    print_json,
    print_table,
    read_design,
    user_errors,
    warn,
)
from cellact.errors import DesignError, ModelError

FormulationOpt = Annotated[str, typer.Option("--formulation",
                                             help="derived (cellact's derivation) or paper "
                                                  "(the printed eqs. 10-15).")]
BiasOpt = Annotated[str, typer.Option("--bias", help='DC bias voltage of the operating point, '
                                                     'e.g. "50 V".')]


def option_quantity(raw: str, kind: str, option: str, default_unit: str) -> float:
    """An option's value in SI; a bare number is taken in ``default_unit``."""
    from cellact.units import parse_quantity

    text = raw.strip()
    try:
        float(text)
        text = f"{text} {default_unit}"
    except ValueError:
        pass
    return parse_quantity(text, kind, option)


@app.command()
@user_errors
def modes(file: FileArg = None, set_: SetOpt = None, json: JsonOpt = False,
          formulation: FormulationOpt = "derived", bias: BiasOpt = "0 V",
          lowest: Annotated[int | None, typer.Option(
              help="Only the lowest K modes (sparse solver, for long chains).")] = None,
          ) -> None:
    """Natural frequencies, mode shapes, modal masses and zeros of Δr4/V."""
    from cellact.analysis.modes import analyze_modes
    from cellact.dynamics.formulations import linearize
    from cellact.report.jsonify import modes_json
    from cellact.report.tables import modes_table

    design = read_design(file, set_)
    volts = option_quantity(bias, "voltage", "--bias", "V")
    result = analyze_modes(linearize(design, formulation, volts), lowest=lowest)
    if json:
        print_json(modes_json(result))
    else:
        print_table(modes_table(result))


@app.command()
@user_errors
def bode(file: FileArg = None, set_: SetOpt = None, json: JsonOpt = False,
         formulation: FormulationOpt = "derived", bias: BiasOpt = "0 V",
         input: Annotated[str, typer.Option("--input", help="voltage or force (f0).")] = "voltage",
         output: Annotated[str, typer.Option(
             "--output", help="output (Δr4 at the top), phi_I, y_pI or stroke_I.")] = "output",
         fmin: Annotated[str, typer.Option(help="Lowest frequency (Hz).")] = "0.3 Hz",
         fmax: Annotated[str, typer.Option(help="Highest frequency (Hz).")] = "500 Hz",
         points: Annotated[int, typer.Option(help="Frequency points (log spaced).")] = 1000,
         csv_: Annotated[bool, typer.Option("--csv", help="Print CSV.")] = False,
         figure: Annotated[Path | None, typer.Option(
             help="Write a Bode figure (.png or .svg).")] = None,
         ) -> None:
    """Frequency response of an input/output pair, with resonance and antiresonance markers."""
    from cellact.analysis.frequency import frequency_response, log_grid
    from cellact.dynamics.formulations import linearize

    design = read_design(file, set_)
    if figure is not None:
        _check_figure(figure)
    model = linearize(design, formulation, option_quantity(bias, "voltage", "--bias", "V"))
    grid = log_grid(option_quantity(fmin, "frequency", "--fmin", "Hz"),
                    option_quantity(fmax, "frequency", "--fmax", "Hz"), points)
    fr = frequency_response(model, grid, input, output)
    if figure is not None:
        from cellact.plots.dynamics import bode_figure  # matplotlib: only for a figure

        _save(bode_figure(fr, title=f"{design.name}: {output}/{input}"), figure)
    h = fr.response[0]
    if csv_:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["frequency_hz", f"magnitude_{fr.unit.replace('/', '_per_')}",
                    "magnitude_db", "phase_deg", "real", "imag"])
        for f, x, db, ph in zip(fr.frequency_hz, h, fr.magnitude_db[0], fr.phase_deg[0],
                                strict=True):
            w.writerow([f"{f:.10g}", f"{abs(x):.10g}", f"{db:.6f}", f"{ph:.6f}",
                        f"{x.real:.10g}", f"{x.imag:.10g}"])
        out.file.write(buf.getvalue())
    elif json:
        print_json({"formulation": formulation, "input": input, "output": output,
                    "unit": fr.unit, "frequency_hz": fr.frequency_hz.tolist(),
                    "magnitude": np.abs(h).tolist(), "phase_deg": fr.phase_deg[0].tolist(),
                    "resonances_hz": fr.resonances_hz[0].tolist(),
                    "antiresonances_hz": fr.antiresonances_hz[0].tolist()})
    else:
        from cellact.report.tables import Table

        rows = [("resonance", f"{f:.4g} Hz") for f in fr.resonances_hz[0]]
        rows += [("antiresonance", f"{f:.4g} Hz") for f in fr.antiresonances_hz[0]]
        k = int(np.argmax(np.abs(h)))
        rows.append(("peak |H|", f"{abs(h[k]):.4g} {fr.unit} at {fr.frequency_hz[k]:.4g} Hz"))
        rows.append(("|H| at the lowest frequency",
                     f"{abs(h[0]):.4g} {fr.unit} at {fr.frequency_hz[0]:.4g} Hz"))
        print_table(Table(f"{output}/{input} ({formulation})", ("", "value"), tuple(rows),
                          note="Use --csv or --json for the whole response, --figure for "
                               "a plot."))
    warn(fr.notes)


def _check_figure(path: Path) -> None:
    if path.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise DesignError(f"--figure {path}: expected a .png, .svg or .pdf file name")


def _save(fig, path: Path) -> None:  # noqa: ANN001
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=120)
    tmp.replace(path)


@app.command()
@user_errors
def simulate(
    file: FileArg = None, set_: SetOpt = None,
    input: Annotated[str, typer.Option(
        "--input", help="chirp, step, sine (at the largest level inside the design's linear "
                        "range unless --amplitude/--vmax is given), experiment (the paper's "
                        "0.3-500 Hz, 0-50 V chirp), or a CSV file of time (s) and voltage "
                        "(V).")] = "chirp",
    amplitude: Annotated[str | None, typer.Option(
        help="Step or sine amplitude (default: the largest in the linear range).")] = None,
    frequency: Annotated[str, typer.Option(help="Sine frequency.")] = "40 Hz",
    offset: Annotated[str, typer.Option(help="Sine offset.")] = "0 V",
    chirp_start: Annotated[str, typer.Option(help="Chirp start frequency.")] = "0.3 Hz",
    chirp_end: Annotated[str, typer.Option(help="Chirp end frequency.")] = "500 Hz",
    vmin: Annotated[str, typer.Option(help="Chirp minimum voltage.")] = "0 V",
    vmax: Annotated[str | None, typer.Option(
        help="Chirp maximum voltage (default: the largest in the linear range).")] = None,
    sweep: Annotated[str, typer.Option(help="Chirp sweep: linear or logarithmic.")] = "linear",
    duration: Annotated[str, typer.Option(help="Length of the run.")] = "1 s",
    sample_rate: Annotated[str, typer.Option(help="Output sample rate.")] = "5000 Hz",
    outputs: Annotated[str, typer.Option(
        help="Comma-separated outputs: output, phi_I, y_pI, stroke_I.")] = "output",
    linear: Annotated[bool, typer.Option(help="Also run the linear model.")] = True,
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file", help="Write the time series (.csv or .nc).")] = None,
    figure: Annotated[Path | None, typer.Option(help="Write a figure (.png or .svg).")] = None,
) -> None:
    """Time simulation of the nonlinear equations (exact trigonometry) beside the linear ones."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from cellact.analysis.excitation import DRIVES, drive_signal
    from cellact.analysis.simulate import simulate as run

    design = read_design(file, set_)
    length = option_quantity(duration, "time", "--duration", "s")
    rate = option_quantity(sample_rate, "frequency", "--sample-rate", "Hz")
    if output_file is not None and output_file.suffix.lower() not in (".csv", ".nc"):
        raise DesignError(f"-o {output_file}: expected a .csv or .nc (NetCDF) file name")
    if figure is not None:
        _check_figure(figure)
    source = None if file is None else Path(file)
    for target in (output_file, figure):
        if target is not None and source is not None and source.exists() and \
                target.resolve() == source.resolve():
            raise DesignError(f"{target}: is the design file; it is never overwritten")
    drive_note = ""
    if input in DRIVES:
        level = None if amplitude is None else option_quantity(amplitude, "voltage",
                                                                "--amplitude", "V")
        drive = drive_signal(
            design, input, length, amplitude=level,
            frequency=option_quantity(frequency, "frequency", "--frequency", "Hz"),
            offset=option_quantity(offset, "voltage", "--offset", "V"),
            band_hz=(option_quantity(chirp_start, "frequency", "--chirp-start", "Hz"),
                     option_quantity(chirp_end, "frequency", "--chirp-end", "Hz")),
            v_min=option_quantity(vmin, "voltage", "--vmin", "V"),
            v_max=None if vmax is None else option_quantity(vmax, "voltage", "--vmax", "V"),
            sweep=sweep)
        signal, drive_note = drive.signal, drive.note
    else:
        signal = _read_signal(Path(input))
    names = [s.strip() for s in outputs.split(",") if s.strip()]
    with Progress(TextColumn("simulate"), BarColumn(), TimeElapsedColumn(), console=err,
                  transient=True) as progress:
        task = progress.add_task("simulate", total=1.0)
        sim = run(design, signal, length, rate, names, linear,
                  progress=lambda f: progress.update(task, completed=f))
    if output_file is not None:
        _write_simulation(sim, output_file)
    if figure is not None:
        from cellact.plots.dynamics import time_response_figure  # matplotlib: only for a figure

        series = {f"{k} (nonlinear)": v for k, v in sim.nonlinear.items() if k == "output"}
        series |= {f"{k} (linear)": v for k, v in sim.linear.items() if k == "output"}
        _save(time_response_figure(sim.time, sim.voltage, series, sim.signal), figure)
    from cellact.report.tables import Table

    rows = []
    for name, values in sim.nonlinear.items():
        unit = "rad" if name.startswith("phi") else "m"
        row = [name, f"{np.max(values):.5g} {unit}", f"{np.min(values):.5g} {unit}"]
        if sim.linear:
            lin = sim.linear[name]
            row += [f"{np.max(lin):.5g} {unit}", f"{np.min(lin):.5g} {unit}"]
        rows.append(tuple(row))
    cols: tuple[str, ...] = ("output", "max (nonlinear)", "min (nonlinear)")
    if sim.linear:
        cols += ("max (linear)", "min (linear)")
    print_table(Table(f"{sim.signal}, {len(sim.time)} samples", cols, tuple(rows)))
    if drive_note:
        err.print(drive_note, markup=False, highlight=False)
    warn(sim.warnings)
    if output_file is not None:
        out.print(f"written {output_file}")


def _read_signal(path: Path):  # noqa: ANN202
    from cellact.analysis import signals

    if not path.exists():
        raise DesignError(f"--input {path}: expected chirp, step, sine or an existing CSV file")
    try:
        data = np.genfromtxt(path, delimiter=",", skip_header=1, dtype=float)
    except (OSError, ValueError) as exc:
        raise DesignError(f"--input {path}: cannot read it as CSV ({exc})") from None
    if data.ndim != 2 or data.shape[1] < 2:
        raise ModelError(f"--input {path}: expected a header row and two columns, time (s) "
                         "and voltage (V)")
    return signals.sampled(data[:, 0], data[:, 1], str(path))


def _write_simulation(sim, path: Path) -> None:  # noqa: ANN001
    tmp = path.with_name(f".{path.name}.tmp")
    if path.suffix.lower() == ".nc":
        sim.to_dataset().to_netcdf(tmp, engine="scipy")
    else:
        columns = {"time_s": sim.time, "voltage_v": sim.voltage}
        for label, series in (("nonlinear", sim.nonlinear), ("linear", sim.linear)):
            for name, values in series.items():
                unit = "rad" if name.startswith("phi") else "m"
                columns[f"{name}_{label}_{unit}"] = values
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(list(columns))
            for row in zip(*columns.values(), strict=True):
                w.writerow([f"{x:.10g}" for x in row])
    tmp.replace(path)


__all__ = ["modes", "bode", "simulate", "option_quantity"]
