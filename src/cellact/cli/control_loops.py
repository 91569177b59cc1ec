"""Commands of control: servo (loop analysis and design) and resonate (PLL drive)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from cellact.cli.app import FileArg, JsonOpt, SetOpt, app
from cellact.cli.common import out, print_json, print_table, read_design, user_errors, warn
from cellact.cli.dynamics import FormulationOpt, _check_figure, _save, option_quantity
from cellact.errors import DesignError


def _default_output(design) -> str:  # noqa: ANN001
    load = design.load
    return "load_1" if load is not None and load.network().chain else "output"


def _loop_json(r) -> dict:  # noqa: ANN001
    step = None if r.step is None else {
        "rise_time_s": r.step.rise_time_s, "settling_time_s": r.step.settling_time_s,
        "overshoot": r.step.overshoot, "steady_state_error": r.step.steady_state_error}
    return {"stable": r.stable, "sign": r.sign,
            "gain_margins_db": list(r.gain_margins_db),
            "phase_crossover_hz": list(r.phase_crossover_hz),
            "phase_margins_deg": list(r.phase_margins_deg), "crossover_hz": list(r.crossover_hz),
            "closed_loop_poles_max_real": float(max(r.closed_loop_poles.real)),
            "step": step}


@app.command()
@user_errors
def servo(
    file: FileArg = None, set_: SetOpt = None, json: JsonOpt = False,
    compensator: Annotated[str | None, typer.Option(
        help='C(s) as a rational expression, e.g. "(30*s + 1)/s^4 * 1e9/(0.006*s + 1)^3" '
             "(default: the paper's, eqs. 17-19).")] = None,
    design_: Annotated[bool, typer.Option("--design", help="Design a compensator.")] = False,
    bandwidth: Annotated[str, typer.Option(help="Crossover for --design.")] = "1 Hz",
    gm: Annotated[str, typer.Option(help="Minimum gain margin for --design, dB.")] = "14 dB",
    pm: Annotated[str, typer.Option(help="Minimum phase margin for --design.")] = "45 deg",
    input: Annotated[str, typer.Option("--input", help="force (f0) or voltage.")] = "force",
    output: Annotated[str | None, typer.Option(
        "--output", help="Measured output (default: the wing, load_1, with a flapping wing).")]
    = None,
    formulation: FormulationOpt = "derived",
    step: Annotated[str, typer.Option(help="Step of the nonlinear closed-loop run.")] = "0.1 mm",
    figure: Annotated[Path | None, typer.Option(help="Write the step responses (.png/.svg).")]
    = None,
    loop_figure: Annotated[Path | None, typer.Option(
        help="Write the loop's Bode and Nyquist plots (.png/.svg).")] = None,
) -> None:
    """Loop analysis of a compensator (margins at every crossover, stability, step metrics),
    or its design for a bandwidth and margins; then a closed-loop step on the nonlinear
    model with the stack's voltage limits."""
    from cellact.analysis.closed_loop import servo_step
    from cellact.analysis.servo import DEFINITIONS, analyze_loop, design_compensator
    from cellact.design.compensator import PAPER_COMPENSATOR, parse_compensator
    from cellact.design.paths import with_values
    from cellact.dynamics.formulations import linearize
    from cellact.plots.control import servo_figure
    from cellact.report.tables import Table

    design = read_design(file, set_)
    if design.servo is not None:
        compensator = compensator or (None if design_ else design.servo.compensator)
        input = design.servo.input if input == "force" else input
        output = output or design.servo.output or None
    out_name = output or _default_output(design)
    for path in (figure, loop_figure):
        if path is not None:
            _check_figure(path)
    bias = design.stack.max_voltage / 2
    if design_:
        if compensator is not None:
            raise DesignError("give either --compensator or --design, not both")
        gm_db = _db(gm)
        pm_deg = math.degrees(option_quantity(pm, "angle", "--pm", "deg"))
        bw = option_quantity(bandwidth, "frequency", "--bandwidth", "Hz")
        variants = [design]
        if design.load is not None and hasattr(design.load, "wing_mass"):
            m = design.load.wing_mass
            variants += [with_values(design, {"load.wing_mass": m / 2}),
                         with_values(design, {"load.wing_mass": 2 * m})]
        models = [linearize(d, formulation, bias) for d in variants]
        factors, results = design_compensator(models, bw, gm_db, pm_deg, input, out_name)
        labels = ["nominal", "wing mass halved", "wing mass doubled"][:len(results)]
    else:
        text = compensator or PAPER_COMPENSATOR
        factors = [parse_compensator(text)]
        results = [analyze_loop(linearize(design, formulation, bias if formulation == "derived"
                                          else 0.0), factors, input, out_name)]
        labels = ["nominal"]
    reference = option_quantity(step, "length", "--step", "mm")
    run = servo_step(design, factors, reference, _duration(results[0]), input=input,
                     output=out_name) if results[0].stable else None
    if figure is not None:
        _save(servo_figure(results[0], run), figure)
    if loop_figure is not None:
        from cellact.analysis.frequency import log_grid
        from cellact.analysis.servo import loop_response
        from cellact.plots.control import loop_figure as draw_loop

        grid = log_grid(0.01, 1000.0, 3000)
        model = linearize(design, formulation, bias if formulation == "derived" else 0.0)
        _save(draw_loop(grid, loop_response(model, factors, grid, input, out_name), results[0],
                        f"{out_name}/{input}"), loop_figure)
    if json:
        from cellact.analysis.servo import expand

        c = expand(factors)
        data = {"compensator": {"num": c.num.tolist(), "den": c.den.tolist()},
                "input": input, "output": out_name, "formulation": formulation,
                **_loop_json(results[0]),
                "plants": {lab: _loop_json(r) for lab, r in zip(labels, results, strict=True)},
                "definitions": DEFINITIONS}
        if run is not None:
            data["nonlinear"] = {"saturated_fraction": run.saturated_fraction,
                                 "bias_voltage": run.bias_voltage,
                                 "step": None if run.step is None else {
                                     "rise_time_s": run.step.rise_time_s,
                                     "settling_time_s": run.step.settling_time_s,
                                     "overshoot": run.step.overshoot},
                                 "warnings": list(run.warnings)}
        print_json(data)
    else:
        rows = []
        for lab, r in zip(labels, results, strict=True):
            s = r.step
            rows.append((lab, "yes" if r.stable else "NO",
                         ", ".join(f"{g:.3g} dB @ {f:.3g} Hz" for g, f in
                                   zip(r.gain_margins_db, r.phase_crossover_hz, strict=True))
                         or "none",
                         ", ".join(f"{p:.3g}° @ {f:.3g} Hz" for p, f in
                                   zip(r.phase_margins_deg, r.crossover_hz, strict=True))
                         or "none",
                         "—" if s is None else f"{s.rise_time_s * 1e3:.3g} ms",
                         "—" if s is None else f"{s.settling_time_s * 1e3:.3g} ms",
                         "—" if s is None else f"{s.overshoot:.1%}"))
        print_table(Table(f"{out_name}/{input} with C(s) ({formulation})",
                          ("plant", "stable", "gain margins", "phase margins", "rise",
                           "settling", "overshoot"), tuple(rows),
                          note="; ".join(f"{k}: {v}" for k, v in DEFINITIONS.items()
                                         if k in ("gain_margin", "phase_margin", "rise_time",
                                                  "settling_time"))))
        if run is not None and run.step is not None:
            out.print(f"nonlinear step of {reference * 1e3:g} mm about {run.bias_voltage:g} V: "
                      f"rise {run.step.rise_time_s * 1e3:.3g} ms, settling "
                      f"{run.step.settling_time_s * 1e3:.3g} ms, saturated "
                      f"{run.saturated_fraction:.1%} of the time")
    if run is not None:
        warn(run.warnings)


def _db(text: str) -> float:
    t = text.strip().lower().removesuffix("db").strip()
    try:
        return float(t)
    except ValueError:
        raise DesignError(f"--gm {text!r}: expected a gain margin in dB, e.g. \"14 dB\"") from None


def _duration(r) -> float:  # noqa: ANN001
    if r.step is None or not math.isfinite(r.step.settling_time_s):
        return 2.0
    return float(min(max(3 * r.step.settling_time_s, 0.5), 10.0))


@app.command()
@user_errors
def resonate(
    file: FileArg = None, set_: SetOpt = None, json: JsonOpt = False,
    duration: Annotated[str, typer.Option(help="Length of the run.")] = "60 s",
    amplitude: Annotated[str, typer.Option(help="Drive amplitude about V_max/2.")] = "0.5 V",
    wing_mass: Annotated[str | None, typer.Option(
        help="Wing mass after half the run (default: doubled).")] = None,
    figure: Annotated[Path | None, typer.Option(help="Write a figure (.png or .svg).")] = None,
) -> None:
    """Drive the loaded actuator at resonance with a phase-locked loop while the wing mass
    changes, beside a drive at the fixed starting resonance."""
    from cellact.analysis.closed_loop import resonant_drive
    from cellact.plots.control import resonance_figure
    from cellact.report.tables import Table

    design = read_design(file, set_)
    if design.load is None or not hasattr(design.load, "wing_mass"):
        raise DesignError("resonate: the design needs a flapping_wing load (see "
                          "examples/flapping_wing.toml)")
    if figure is not None:
        _check_figure(figure)
    new_mass = (2 * design.load.wing_mass if wing_mass is None
                else option_quantity(wing_mass, "mass", "--wing-mass", "g"))
    rd = resonant_drive(design, option_quantity(duration, "time", "--duration", "s"),
                        option_quantity(amplitude, "voltage", "--amplitude", "V"), new_mass,
                        sample_rate=500.0)
    if figure is not None:
        _save(resonance_figure(rd), figure)
    ratio = rd.amplitude / rd.fixed_amplitude if rd.fixed_amplitude > 0 else math.inf
    if json:
        print_json({"natural_frequency_hz": list(rd.natural_frequency_hz),
                    "change_time_s": rd.change_time,
                    "tracking_frequency_hz": {"start": float(rd.frequency_hz[0]),
                                              "at_change": float(rd.frequency_hz[
                                                  rd.time.searchsorted(rd.change_time)]),
                                              "end": float(rd.frequency_hz[-1])},
                    "amplitude_m": rd.amplitude, "fixed_frequency_amplitude_m": rd.fixed_amplitude,
                    "amplification": ratio})
    else:
        print_table(Table("Resonant drive (PLL) against a fixed frequency", ("", "value"), (
            ("first mode before / after the change",
             f"{rd.natural_frequency_hz[0]:.4g} Hz / {rd.natural_frequency_hz[1]:.4g} Hz"),
            ("PLL frequency at the end", f"{rd.frequency_hz[-1]:.4g} Hz"),
            ("stroke amplitude at the end, PLL", f"{rd.amplitude * 1e3:.4g} mm"),
            ("stroke amplitude at the end, fixed", f"{rd.fixed_amplitude * 1e3:.4g} mm"),
            ("amplification", f"{ratio:.3g}x"),
        )))
