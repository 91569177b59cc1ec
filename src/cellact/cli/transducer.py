"""Commands of the electrical port: impedance, power (docs/transducer.md)."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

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
    print_json,
    print_table,
    quantity,
    read_design,
    user_errors,
    warn,
)
from cellact.errors import DesignError

if TYPE_CHECKING:
    from cellact.analysis.budget import Estimate
    from cellact.analysis.power import OperatingPoint, PowerResult

__all__ = ["impedance", "power"]

#: Highest frequency of the electrical port, Hz (as for bode).
MAX_FREQUENCY = 1e9
#: Most frequency points of one run.
MAX_POINTS = 100_000
#: The design ``power`` uses without a FILE: it needs a load that takes power.
POWER_DESIGN = "flapping_wing"
#: Amplitudes of the grid searched for the best points (from 1/N of the largest to it).
GRID_AMPLITUDES = 16

FminOpt = Annotated[str, typer.Option(help="Lowest frequency (Hz).")]
FmaxOpt = Annotated[str, typer.Option(help="Highest frequency (Hz).")]
PointsOpt = Annotated[int, typer.Option(help="Frequency points (log spaced).")]


#: Seconds of one dense complex solve of the port, per frequency and per cubed coordinate
#: (LAPACK's zgesv, measured: 14 ms at 600 coordinates), and per frequency.
_SOLVE_S_N3, _SOLVE_S = 7e-11, 2e-6
#: Complex entries of the port's batched solve at once
#: (:data:`cellact.dynamics.electromechanics._CHUNK`).
_CHUNK = 1 << 22


def _port_budget(design: Any, frequencies: int, columns: int = 1, amplitudes: int = 0,
                 runs: int = 1) -> Estimate:
    """What the dense electrical port takes over ``frequencies`` (``runs`` times): one
    complex n x n solve a frequency with ``columns`` right-hand sides, and for ``power`` the
    (amplitudes x frequencies x n) complex states and their quadratic forms."""
    from cellact.analysis.budget import Estimate

    n = 2 * design.chain.units + (0 if design.load is None else 2)
    batch = min(float(frequencies) * n * n, float(_CHUNK))
    memory = 16.0 * (3 * batch + frequencies * n * columns + 4.0 * amplitudes * frequencies * n)
    seconds = runs * frequencies * (_SOLVE_S + _SOLVE_S_N3 * n**3)
    what = (f"{frequencies:,} frequencies of the electrical port of a {n:,}-coordinate model"
            + (f" x {amplitudes} amplitudes" if amplitudes else ""))
    return Estimate(what, memory, seconds)


def _port_checks(design: Any) -> None:
    """The design's faults before any estimate: a usable capacitance, a chain the dense
    port can solve."""
    from cellact.dynamics.electromechanics import blocked_capacitance, check_port_size

    blocked_capacitance(design.stack)
    check_port_size(design)


def _band(fmin: str, fmax: str, points: int) -> tuple[float, float]:
    low, high = quantity(fmin, "frequency", "--fmin"), quantity(fmax, "frequency", "--fmax")
    if not 0 < low < high:
        raise DesignError(f"--fmin {fmin} and --fmax {fmax}: expected 0 < --fmin < --fmax")
    if high > MAX_FREQUENCY:
        raise DesignError(f"--fmax {fmax}: expected at most {MAX_FREQUENCY / 1e9:g} GHz; "
                          "the mechanical model means nothing that high")
    if not 2 <= points <= MAX_POINTS:
        raise DesignError(f"--points {points}: expected from 2 to {MAX_POINTS:,}")
    return low, high


@app.command()
@user_errors
def impedance(file: FileArg = None, set_: SetOpt = None, json: JsonOpt = False,
              fmin: FminOpt = "0.3 Hz", fmax: FmaxOpt = "500 Hz", points: PointsOpt = 1000,
              bias: Annotated[str, typer.Option(
                  "--bias", help='DC bias voltage of the operating point, e.g. "75 V".')] = "0 V",
              csv_: Annotated[bool, typer.Option("--csv", help="Print CSV.")] = False,
              figure: Annotated[Path | None, typer.Option(
                  help="Write an admittance figure (.png, .svg or .pdf).")] = None,
              force: ForceOpt = False, max_memory: MaxMemoryOpt = "2 GiB",
              max_time: MaxTimeOpt = "1 h") -> None:
    """Electrical admittance Y = I/V of the stacks' port, with the short-circuit resonances,
    open-circuit antiresonances and each mode's effective coupling k_eff."""
    from cellact.analysis.frequency import log_grid
    from cellact.analysis.impedance import analyze_impedance
    from cellact.outputs import FIGURE_SUFFIXES, Outputs

    if csv_ and json:
        raise DesignError("--csv and --json: expected one of them")
    with Outputs(design_inputs(file), force) as tx:
        figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
        design = read_design(file, set_)
        low, high = _band(fmin, fmax, points)
        volts = check_voltage(design, quantity(bias, "voltage", "--bias"), "--bias")
        _port_checks(design)
        check_budget(_port_budget(design, points), max_memory, max_time)
        result = analyze_impedance(design, log_grid(low, high, points), bias_voltage=volts)
        if figure_t is not None:
            from cellact.plots.transducer import admittance_figure  # matplotlib: for a figure

            tx.save_figure(figure_t, admittance_figure(result, f"{design.name}: admittance"))
    y = result.admittance
    if csv_:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["frequency_hz", "magnitude_S", "phase_deg", "real_S", "imag_S"])
        for f, x, ph in zip(result.frequency_hz, y, result.phase_deg, strict=True):
            w.writerow([f"{f:.10g}", f"{abs(x):.10g}", f"{ph:.6f}", f"{x.real:.10g}",
                        f"{x.imag:.10g}"])
        out.file.write(buf.getvalue())
    elif json:
        print_json({
            "design": design.name, "bias_voltage": result.bias_voltage,
            "stacks": result.stacks, "blocked_capacitance": result.blocked_capacitance,
            "free_capacitance": result.free_capacitance,
            "model_free_capacitance": result.model_free_capacitance,
            "dielectric_loss_tangent": result.dielectric_loss_tangent,
            "mechanical_loss_tangent": result.mechanical_loss_tangent,
            "frequency_hz": result.frequency_hz.tolist(),
            "admittance_real": y.real.tolist(), "admittance_imag": y.imag.tolist(),
            "magnitude": abs(y).tolist(), "phase_deg": result.phase_deg.tolist(),
            "modes": [{"mode": i + 1, "resonance_hz": float(fs), "antiresonance_hz": float(fp),
                       "coupling": float(k)} for i, (fs, fp, k) in enumerate(zip(
                           result.resonances_hz, result.antiresonances_hz, result.coupling,
                           strict=True))],
            "notes": list(result.notes)})
    else:
        from cellact.report.tables import Table, hz, show

        rows = [("stacks (in parallel)", str(result.stacks)),
                ("blocked capacitance C0", show(result.blocked_capacitance, "capacitance")),
                ("free capacitance (datasheet)", show(result.free_capacitance, "capacitance")),
                ("low-frequency capacitance of the model",
                 show(result.model_free_capacitance, "capacitance"))]
        print_table(Table(f"{design.name}: electrical port at {show(volts, 'voltage')} bias",
                          ("", "value"), tuple(rows)))
        band = result.in_band()
        modes = tuple((str(i + 1), hz(fs), hz(fp), show(k, "number", 3))
                      for i, (fs, fp, k, inside) in enumerate(zip(
                          result.resonances_hz, result.antiresonances_hz, result.coupling, band,
                          strict=True)) if inside)
        print_table(Table(f"modes in {hz(low)} to {hz(high)}",
                          ("mode", "resonance f_s (short)", "antiresonance f_p (open)", "k_eff"),
                          modes, note="k_eff² = (f_p² - f_s²)/f_p². "
                          + (f"tan δ_m acts on {result.stack_share}. "
                             if result.mechanical_loss_tangent else "")
                          + "Use --csv or --json for Y, --figure for a plot."))
    warn(result.notes)


def _pp_voltage(design: Any, text: str, bias: float) -> float:
    """``--voltage "150 V"``: a peak-to-peak swing about the bias, as an amplitude (V)."""
    raw = text.strip()
    if raw.lower().endswith("vpp"):
        raw = raw[:-2]
    swing = quantity(raw, "voltage", "--voltage")
    if not swing > 0:
        raise DesignError(f"--voltage {text}: expected a positive peak-to-peak voltage")
    low, high = 0.0, float(design.stack.max_voltage)
    minimum = getattr(design.stack, "min_voltage", None)
    low = low if minimum is None else float(minimum)
    if bias - swing / 2 < low - 1e-9 or bias + swing / 2 > high + 1e-9:
        raise DesignError(f"--voltage {text}: {swing:g} V peak to peak about the "
                          f"{bias:g} V bias spans {bias - swing / 2:g} V to "
                          f"{bias + swing / 2:g} V; expected within {low:g} V to the stack's "
                          f"maximum of {high:g} V")
    return swing / 2


def _point_json(p: OperatingPoint | None, mass: float) -> dict[str, float] | None:
    if p is None:
        return None
    return {"frequency_hz": p.frequency_hz, "amplitude": p.amplitude_v,
            "peak_to_peak": 2 * p.amplitude_v, "real_power": p.real_power,
            "load_power": p.load_power, "efficiency": p.efficiency,
            "peak_current": p.peak_current, "power_density": p.load_power / mass,
            "hinge_stress": p.hinge_stress}


#: The per-point arrays of a PowerResult that ``power --json`` lists, SI.
POINT_FIELDS = ("real_power", "reactive_power", "peak_current", "load_power",
                "structural_loss", "dielectric_loss", "stack_loss", "efficiency",
                "power_density", "hinge_stress", "rotation")


def _rows_json(r: PowerResult) -> list[dict[str, Any]]:
    rows = []
    for i, a in enumerate(r.amplitude_v):
        for j, f in enumerate(r.frequency_hz):
            rows.append({
                "frequency_hz": float(f), "amplitude": float(a), "peak_to_peak": float(2 * a),
                **{name: float(getattr(r, name)[i, j]) for name in POINT_FIELDS},
                "within_limits": bool(r.within_limits[i, j]),
                "within_linear_range": bool(r.rotation[i, j] <= r.rotation_limit)})
    return rows


@app.command()
@user_errors
def power(file: FileArg = None, set_: SetOpt = None, json: JsonOpt = False,
          voltage: Annotated[list[str] | None, typer.Option(
              "--voltage", help='Drive swing, PEAK TO PEAK, about the bias: "150 V" (or '
                                '"150 Vpp") is 75 V of amplitude on a 75 V bias. Repeatable. '
                                "Default: the largest swing inside the stack's voltages.")
          ] = None,
          bias: Annotated[str | None, typer.Option(
              "--bias", help="DC bias of the drive (default: half the stack's maximum).")
          ] = None,
          frequency: Annotated[str | None, typer.Option(
              help="Drive frequency of the table (default: the first resonance at the "
                   "bias).")] = None,
          fmin: FminOpt = "1 Hz", fmax: FmaxOpt = "500 Hz",
          points: PointsOpt = 200,
          figure: Annotated[Path | None, typer.Option(
              help="Write power and efficiency against frequency at the largest --voltage "
                   "(.png, .svg or .pdf).")] = None,
          force: ForceOpt = False, max_memory: MaxMemoryOpt = "2 GiB",
          max_time: MaxTimeOpt = "1 h") -> None:
    """Amplifier power (real, reactive), peak current, power into the load, efficiency and
    W/kg under V(t) = bias + V_a cos ωt, and the best efficiency and the largest load power
    within the voltage and hinge-stress limits over --fmin..--fmax. Without FILE: the
    flapping-wing design."""
    import dataclasses

    import numpy as np

    from cellact.analysis.power import (
        MUSCLE_POWER_DENSITY,
        analyze_power,
        drive_limits,
        power_map,
    )
    from cellact.outputs import FIGURE_SUFFIXES, Outputs

    with Outputs(design_inputs(file), force) as tx:
        figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
        design = read_design(file, set_, POWER_DESIGN)
        low, high = _band(fmin, fmax, points)
        volts = (design.stack.max_voltage / 2 if bias is None else
                 check_voltage(design, quantity(bias, "voltage", "--bias"), "--bias"))
        _, _, largest = drive_limits(design, volts)
        if voltage:
            amps = np.array([_pp_voltage(design, v, volts) for v in voltage])
        elif largest > 0:
            amps = np.array([largest])
        else:
            raise DesignError(f"--bias {volts:g} V: at a limit of the stack's voltages, so no "
                              "swing fits; expected a bias inside them")
        freq = None if frequency is None else np.array(
            [quantity(frequency, "frequency", "--frequency")])
        if freq is not None and not 0 < freq[0] <= MAX_FREQUENCY:
            raise DesignError(f"--frequency {frequency}: expected a positive frequency up to "
                              f"{MAX_FREQUENCY / 1e9:g} GHz")
        _port_checks(design)
        marks = 2 * (2 * design.chain.units + 2)  # resonances added to the grid
        grid_cost = _port_budget(design, points + marks, 2, GRID_AMPLITUDES,
                                 2 if figure_t is not None else 1)
        table_cost = _port_budget(design, 1, 2, len(amps))
        check_budget(dataclasses.replace(grid_cost, memory=max(grid_cost.memory,
                                                               table_cost.memory),
                                         seconds=grid_cost.seconds + table_cost.seconds),
                     max_memory, max_time)
        table = analyze_power(design, freq, amps, volts)
        grid = power_map(design, (low, high), points, GRID_AMPLITUDES, volts)
        if figure_t is not None:
            from cellact.plots.transducer import power_figure  # matplotlib: for a figure

            top = analyze_power(design, grid.frequency_hz, amps[-1:], volts)
            tx.save_figure(figure_t, power_figure(top, title=f"{design.name}: power at "
                                                  f"{2 * amps[-1]:.4g} V peak to peak"))
    best, most = grid.best_efficiency, grid.largest_power
    if json:
        print_json({
            "design": design.name, "bias_voltage": table.bias_voltage, "mass": table.mass,
            "first_resonance_hz": float(table.resonances_hz[0]),
            "muscle_power_density": list(MUSCLE_POWER_DENSITY),
            "yield_strength": table.yield_strength, "voltage_range": list(table.voltage_range),
            "points": _rows_json(table),
            "band_hz": [low, high], "grid_points": points, "grid_amplitudes": len(grid.amplitude_v),
            "best_efficiency": _point_json(best, grid.mass),
            "largest_power": _point_json(most, grid.mass),
            "rotation_limit": table.rotation_limit,
            "stack_loss_acts_on": table.stack_share, "notes": list(table.notes)})
    else:
        _print_power(design, table, best, most, (low, high),
                     takes_power=bool(np.any(grid.load_power > 0)))
    linearity = [table.linearity_note(i, j) for i in range(len(table.amplitude_v))
                 for j in range(len(table.frequency_hz))]
    warn([*table.notes, *(n for n in linearity if n)])


def _print_power(design: Any, r: PowerResult, best: OperatingPoint | None,
                 most: OperatingPoint | None, band: tuple[float, float],
                 takes_power: bool = True) -> None:
    from cellact.analysis.power import MUSCLE_POWER_DENSITY
    from cellact.report.tables import Table, hz, show
    from cellact.units import format_number

    def w(x: float, unit: str = "W") -> str:
        return format_number(x, 4, unit)

    rows = []
    for i, a in enumerate(r.amplitude_v):
        for j, f in enumerate(r.frequency_hz):
            rows.append((hz(f), f"{format_number(2 * a, 4, 'V')} pp", w(r.real_power[i, j]),
                         w(r.reactive_power[i, j], "var"), w(r.peak_current[i, j], "A"),
                         w(r.load_power[i, j]), show(float(r.efficiency[i, j]), "fraction", 3),
                         w(r.power_density[i, j], "W/kg"),
                         show(float(r.hinge_stress[i, j]), "stress", 3)
                         + ("" if r.within_limits[i, j] else " (over a limit)")))
    lo, hi = MUSCLE_POWER_DENSITY
    print_table(Table(
        f"{design.name}: drive about {show(r.bias_voltage, 'voltage')}",
        ("frequency", "swing", "P real", "Q reactive", "I peak", "P load", "efficiency",
         "W/kg", "hinge stress"), tuple(rows),
        note=f"Actuator mass {show(r.mass, 'mass')}; muscle gives {lo:g}-{hi:g} W/kg. "
             f"First resonance at the bias: {hz(float(r.resonances_hz[0]))}. "
             + (f"tan δ_m acts on {r.stack_share}." if r.stack_share else "")))
    best_rows = []
    for label, p in (("best efficiency", best), ("largest load power", most)):
        if p is None:
            why = "none inside the limits" if takes_power else "the load takes no power"
            best_rows.append((label, "—", why, "", "", ""))
            continue
        best_rows.append((label, hz(p.frequency_hz), f"{format_number(2 * p.amplitude_v, 4, 'V')}"
                          " pp", show(p.efficiency, "fraction", 3), w(p.load_power),
                          w(p.load_power / r.mass, "W/kg")))
    limit = ("" if r.yield_strength is None else
             f", hinge stress below {show(r.yield_strength, 'stress', 3)}")
    print_table(Table(f"within {show(r.voltage_range[0], 'voltage')} to "
                      f"{show(r.voltage_range[1], 'voltage')}{limit}, {hz(band[0])} to "
                      f"{hz(band[1])}", ("", "frequency", "swing", "efficiency", "P load",
                                         "W/kg"), tuple(best_rows)))
