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
    ForceOpt,
    MaxMemoryOpt,
    MaxTimeOpt,
    check_budget,
    check_drive,
    check_voltage,
    design_inputs,
    err,
    out,
    print_json,
    print_table,
    quantity,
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


def _bias(design, text: str) -> float:  # noqa: ANN001
    """``--bias``: a DC operating point within the stack's limits."""
    return check_voltage(design, quantity(text, "voltage", "--bias"), "--bias")


def _ndof(design) -> int:  # noqa: ANN001
    """Coordinates of the chain model, for an estimate: two per unit, two for a load."""
    return 2 * design.chain.units + (0 if design.load is None else 2)


#: Highest frequency a frequency response is computed at, Hz.
MAX_FREQUENCY = 1e9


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
    volts = _bias(design, bias)
    model = linearize(design, formulation, volts)
    if lowest is not None and lowest > model.ndof:
        raise DesignError(f"--lowest {str(lowest)[:30]}: the model has {model.ndof:,} modes; "
                          f"expected from 1 to {model.ndof:,}")
    result = analyze_modes(model, lowest=lowest)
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
         force: ForceOpt = False, max_memory: MaxMemoryOpt = "2 GiB", max_time: MaxTimeOpt = "1 h",
         ) -> None:
    """Frequency response of an input/output pair, with resonance and antiresonance markers."""
    from cellact.analysis.budget import frequency_response as estimate
    from cellact.analysis.frequency import frequency_response, log_grid
    from cellact.dynamics.formulations import linearize
    from cellact.outputs import FIGURE_SUFFIXES, Outputs

    with Outputs(design_inputs(file), force) as tx:
        figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
        design = read_design(file, set_)
        volts = _bias(design, bias)
        low, high = quantity(fmin, "frequency", "--fmin"), quantity(fmax, "frequency", "--fmax")
        if high > MAX_FREQUENCY:
            raise DesignError(f"--fmax {fmax}: expected at most {MAX_FREQUENCY / 1e9:g} GHz; "
                              "the mechanical model means nothing that high")
        if points < 2:
            raise DesignError(f"--points {points}: expected at least 2")
        check_budget(estimate(points, _ndof(design), text=csv_ or json), max_memory, max_time)
        model = linearize(design, formulation, volts)
        grid = log_grid(low, high, points)
        fr = frequency_response(model, grid, input, output)
        if figure_t is not None:
            from cellact.plots.dynamics import bode_figure  # matplotlib: only for a figure

            tx.save_figure(figure_t, bode_figure(fr, title=f"{design.name}: {output}/{input}"))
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
        from cellact.analysis.frequency import interpolated_peak

        f_peak, h_peak = interpolated_peak(fr.frequency_hz, h)
        rows.append(("peak |H|", f"{h_peak:.4g} {fr.unit} at {f_peak:.4g} Hz"))
        rows.append(("|H| at the lowest frequency",
                     f"{abs(h[0]):.4g} {fr.unit} at {fr.frequency_hz[0]:.4g} Hz"))
        print_table(Table(f"{output}/{input} ({formulation})", ("", "value"), tuple(rows),
                          note="Use --csv or --json for the whole response, --figure for "
                               "a plot."))
    warn(fr.notes)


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
    force: ForceOpt = False, max_memory: MaxMemoryOpt = "2 GiB", max_time: MaxTimeOpt = "1 h",
) -> None:
    """Time simulation of the nonlinear equations (exact trigonometry) beside the linear ones."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from cellact.analysis.budget import time_simulation
    from cellact.analysis.excitation import DRIVES, drive_signal
    from cellact.analysis.simulate import simulate as run
    from cellact.outputs import FIGURE_SUFFIXES, Outputs

    signal_file = [] if input in DRIVES else [Path(input)]
    tx = Outputs([*design_inputs(file), *signal_file], force)  # committed below, after the run
    series_t = tx.file(output_file, "-o", (".csv", ".nc"))
    figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
    design = read_design(file, set_)
    length = quantity(duration, "time", "--duration")
    rate = quantity(sample_rate, "frequency", "--sample-rate")
    if not (length > 0 and rate > 0):
        raise DesignError(f"--duration {duration} and --sample-rate {sample_rate}: expected "
                          "positive values")
    names = [s.strip() for s in outputs.split(",") if s.strip()]
    fastest = (quantity(frequency, "frequency", "--frequency") if input == "sine" else
               quantity(chirp_end, "frequency", "--chirp-end") if input == "chirp" else 500.0)
    if input in ("sine", "chirp") and fastest > rate / 2:
        option = "--frequency" if input == "sine" else "--chirp-end"
        raise DesignError(f"{option} = {fastest:g} Hz: above the Nyquist frequency "
                          f"{rate / 2:g} Hz of --sample-rate {sample_rate}; expected at most that")
    if input == "chirp" and vmax is not None and \
            quantity(vmin, "voltage", "--vmin") >= quantity(vmax, "voltage", "--vmax"):
        raise DesignError(f"--vmin {vmin} and --vmax {vmax}: expected --vmin below --vmax")
    check_budget(time_simulation(length, rate, _ndof(design), max(1, len(names)), linear,
                                 fastest, text=output_file is not None and
                                 output_file.suffix.lower() == ".csv"), max_memory, max_time)
    drive_note = ""
    if input in DRIVES:
        level = None if amplitude is None else quantity(amplitude, "voltage",
                                                                "--amplitude")
        drive = drive_signal(
            design, input, length, amplitude=level,
            frequency=quantity(frequency, "frequency", "--frequency"),
            offset=quantity(offset, "voltage", "--offset"),
            band_hz=(quantity(chirp_start, "frequency", "--chirp-start"),
                     quantity(chirp_end, "frequency", "--chirp-end")),
            v_min=quantity(vmin, "voltage", "--vmin"),
            v_max=None if vmax is None else quantity(vmax, "voltage", "--vmax"),
            sweep=sweep)
        signal, drive_note = drive.signal, drive.note
    else:
        signal = _read_signal(Path(input))
    _check_signal(design, signal, length, rate, input)
    with tx:
        with Progress(TextColumn("simulate"), BarColumn(), TimeElapsedColumn(), console=err,
                      transient=True) as progress:
            task = progress.add_task("simulate", total=1.0)
            sim = run(design, signal, length, rate, names, linear,
                      progress=lambda f: progress.update(task, completed=f))
        if series_t is not None:
            suffix = series_t.path.suffix
            tx.write(series_t, lambda tmp: _write_simulation(sim, tmp, suffix))
        if figure_t is not None:
            from cellact.plots.dynamics import time_response_figure  # matplotlib: for a figure

            series = {f"{k} (nonlinear)": v for k, v in sim.nonlinear.items() if k == "output"}
            series |= {f"{k} (linear)": v for k, v in sim.linear.items() if k == "output"}
            tx.save_figure(figure_t, time_response_figure(sim.time, sim.voltage, series,
                                                          sim.signal))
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


def _check_signal(design, signal, length: float, rate: float, what: str) -> None:  # noqa: ANN001
    """The drive's voltages over the run, checked against the stack's limits."""
    # the output samples (where the run reads the drive) and a grid four times finer
    samples = int(round(length * rate)) + 1
    t = np.union1d(np.linspace(0.0, length, samples),
                   np.linspace(0.0, length, int(min(4 * samples + 1, 2_000_001))))
    v = np.asarray(signal.voltage(t), dtype=float)
    if not np.all(np.isfinite(v)):
        raise DesignError(f"--input {what}: the drive has NaN or infinite voltages")
    check_drive(design, float(np.min(v)), float(np.max(v)),
                f"--input {what} ({signal.description})")


def _write_simulation(sim, tmp: Path, suffix: str) -> None:  # noqa: ANN001
    """The time series as NetCDF or CSV, written to ``tmp``.

    The CSV's header gives each column's unit in brackets (``time [s]``, ``voltage [V]``,
    ``output_nonlinear [m]``), so that ``cellact frf`` and ``cellact fit`` read it back.
    """
    if suffix.lower() == ".nc":
        sim.to_dataset().to_netcdf(tmp, engine="scipy")
    else:
        columns = {"time [s]": sim.time, "voltage [V]": sim.voltage}
        for label, series in (("nonlinear", sim.nonlinear), ("linear", sim.linear)):
            for name, values in series.items():
                unit = "rad" if name.startswith("phi") else "m"
                columns[f"{name}_{label} [{unit}]"] = values
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(list(columns))
            for row in zip(*columns.values(), strict=True):
                w.writerow([f"{x:.10g}" for x in row])


__all__ = ["modes", "bode", "simulate"]
