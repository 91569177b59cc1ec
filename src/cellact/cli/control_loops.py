"""Commands of control: servo (loop analysis and design) and resonate (PLL drive)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from cellact.cli.app import FileArg, JsonOpt, SetOpt, app
from cellact.cli.common import (
    ForceOpt,
    MaxMemoryOpt,
    MaxTimeOpt,
    check_budget,
    check_drive,
    design_inputs,
    out,
    print_json,
    print_table,
    quantity,
    read_design,
    user_errors,
    warn,
)
from cellact.cli.dynamics import FormulationOpt
from cellact.errors import DesignError

#: The design ``servo`` and ``resonate`` use without a FILE: the flapping wing, the paper's
#: servo loop (Sec. V, with its ``[servo]`` table).
LOOP_DESIGN = "flapping_wing"


def _poly(c) -> str:  # noqa: ANN001
    """Polynomial coefficients (highest power first) as compensator text."""
    terms: list[tuple[str, str]] = []
    n = len(c) - 1
    for i, a in enumerate(c):
        a, power = float(a), n - i
        if a == 0:
            continue
        mag = f"{abs(a):.15g}"
        term = mag if power == 0 else f"{mag}*s" if power == 1 else f"{mag}*s^{power}"
        terms.append(("-" if a < 0 else "+", term))
    if not terms:
        return "(0)"
    first = ("-" if terms[0][0] == "-" else "") + terms[0][1]
    return "(" + first + "".join(f" {sign} {t}" for sign, t in terms[1:]) + ")"


def compensator_text(factors) -> str:  # noqa: ANN001
    """Designed factors of C(s) as the text of a design file's ``[servo] compensator``
    (the grammar of :mod:`cellact.design.compensator`, 15 significant digits)."""
    return " * ".join(f"{_poly(f.num)}/{_poly(f.den)}" for f in factors)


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
    output_file: Annotated[Path | None, typer.Option(
        "-o", "--output-file",
        help="Write the design with this compensator (the designed one with --design) as "
             "its [servo] table (a .toml file).")] = None,
    compensate: Annotated[bool, typer.Option(
        "--compensate", help="With the stack's hysteresis: put its exact inverse before the "
                             "plant for the step (the figure and --json); both runs' tracking "
                             "errors are printed.")] = False,
    approach: Annotated[str, typer.Option(
        help="With the stack's hysteresis: how the stack reached the bias: reversal (from the "
             "voltage limit opposite to the step's, so the step starts on a reversal), "
             'loading (up the initial loading curve from 0 V), or a voltage, e.g. "150 V".')]
    = "reversal",
    force: ForceOpt = False, max_memory: MaxMemoryOpt = "2 GiB", max_time: MaxTimeOpt = "1 h",
) -> None:
    """Loop analysis of a compensator (margins at every crossover, stability, step metrics),
    or its design for a bandwidth and margins; then a closed-loop step on the nonlinear
    model with the stack's voltage limits. Without a FILE: the flapping wing's servo loop."""
    from cellact.outputs import FIGURE_SUFFIXES, Outputs

    with Outputs(design_inputs(file), force) as tx:
        targets = (tx.file(figure, "--figure", FIGURE_SUFFIXES),
                   tx.file(loop_figure, "--loop-figure", FIGURE_SUFFIXES),
                   tx.file(output_file, "-o", (".toml",)))
        _servo(tx, targets, file, set_, json, compensator, design_, bandwidth, gm, pm, input,
               output, formulation, step, max_memory, compensate, approach)


def _servo(tx, targets, file, set_, json, compensator, design_, bandwidth, gm, pm,  # noqa: ANN001, PLR0913
           input, output, formulation, step, max_memory, compensate=False,  # noqa: ANN001
           approach="reversal") -> None:  # noqa: ANN001
    import dataclasses

    from cellact.analysis.budget import dense_matrices
    from cellact.analysis.closed_loop import servo_step, tracking_error
    from cellact.analysis.record_checks import flat_stroke
    from cellact.analysis.servo import DEFINITIONS, analyze_loop, design_compensator
    from cellact.design.compensator import PAPER_COMPENSATOR, parse_compensator
    from cellact.design.file import dumps_design
    from cellact.design.paths import with_values
    from cellact.design.servo import Servo
    from cellact.dynamics.formulations import linearize
    from cellact.plots.control import servo_figure
    from cellact.report.tables import Table

    figure_t, loop_t, design_t = targets
    design = read_design(file, set_, LOOP_DESIGN)
    if compensate and design.stack.hysteresis is None:
        raise DesignError("--compensate: the design has no [stack.hysteresis], so there is "
                          "nothing to compensate (fit one with cellact fit-hysteresis)")
    if design.servo is not None:
        if compensator is None and not design_:
            compensator = design.servo.compensator
        input = design.servo.input if input == "force" else input
        output = output or design.servo.output or None
    out_name = output or _default_output(design)
    bias = design.stack.max_voltage / 2
    if design_:
        if compensator is not None:
            raise DesignError("give either --compensator or --design, not both")
        gm_db = _db(gm)
        pm_deg = math.degrees(quantity(pm, "angle", "--pm"))
        if not pm_deg > 0:
            raise DesignError(f"--pm = {pm}: expected a phase margin above 0 deg")
        bw = quantity(bandwidth, "frequency", "--bandwidth")
        variants = [design]
        if design.load is not None and hasattr(design.load, "wing_mass"):
            m = design.load.wing_mass
            variants += [with_values(design, {"load.wing_mass": m / 2}),
                         with_values(design, {"load.wing_mass": 2 * m})]
        models = [linearize(d, formulation, bias) for d in variants]
        check_budget(dense_matrices(models[0].ndof, 4 * len(models)), max_memory)
        factors, results = design_compensator(models, bw, gm_db, pm_deg, input, out_name)
        labels = ["nominal", "wing mass halved", "wing mass doubled"][:len(results)]
    else:
        text = PAPER_COMPENSATOR if compensator is None else compensator
        factors = [parse_compensator(text)]
        model = linearize(design, formulation, bias if formulation == "derived" else 0.0)
        check_budget(dense_matrices(model.ndof), max_memory)
        results = [analyze_loop(model, factors, input, out_name)]
        labels = ["nominal"]
    reference = quantity(step, "length", "--step")
    reach = flat_stroke(design) * (design.load.lever if design.load is not None else 1.0)
    if not 0 < abs(reference) < reach:
        raise DesignError(f"--step {step}: expected a step of the output between 0 and the "
                          f"{reach * 1e3:.4g} mm that takes the rhombus from rest to flat")
    hysteretic = design.stack.hysteresis is not None
    start = _approach(design, approach, reference, input, out_name) if hysteretic else None
    runs = {}
    if results[0].stable:
        for comp in ((False, True) if hysteretic else (False,)):
            runs[comp] = servo_step(design, factors, reference, _duration(results[0]),
                                    input=input, output=out_name, compensate=comp,
                                    approach=start)
    run = runs.get(compensate and hysteretic, None)
    if design_t is not None:
        written = dataclasses.replace(design, servo=Servo(
            compensator=compensator_text(factors) if design_ else
            text, input=input, output=out_name))
        tx.write_text(design_t, dumps_design(written))
    if figure_t is not None:
        tx.save_figure(figure_t, servo_figure(results[0], run))
    if loop_t is not None:
        from cellact.analysis.frequency import log_grid
        from cellact.analysis.servo import loop_response
        from cellact.plots.control import loop_figure as draw_loop

        grid = log_grid(0.01, 1000.0, 3000)
        model = linearize(design, formulation, bias if formulation == "derived" else 0.0)
        tx.save_figure(loop_t, draw_loop(grid, loop_response(model, factors, grid, input,
                                                             out_name), results[0],
                                         f"{out_name}/{input}"))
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
            if hysteretic:
                data["nonlinear"]["hysteresis"] = _hysteresis_json(runs, start, compensate)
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
        if run is not None and hysteretic:
            for comp, hr in runs.items():
                e = tracking_error(hr)
                out.print(f"with hysteresis (from {start:g} V to the bias), "
                          f"{'compensated by its inverse' if comp else 'uncompensated'}: "
                          f"tracking error after {e.after_s * 1e3:.3g} ms (the linear model's "
                          f"settling) {e.rms * 1e6:.3g} um RMS, {e.max * 1e6:.3g} um max, "
                          f"{e.final * 1e6:.3g} um at the end ({e.rms / abs(reference):.2%}, "
                          f"{e.max / abs(reference):.2%}, {e.final / abs(reference):.2%} of "
                          "the step)")
    if run is not None:
        warn(run.warnings)
    if design_t is not None and not json:
        out.print(f"written {design_t.path}")


def _approach(design, text: str, reference: float, input: str, output: str) -> float:  # noqa: ANN001
    """``--approach``: the voltage the stack came from to the bias."""
    from cellact.analysis.closed_loop import reversal_approach

    word = text.strip().lower()
    if word == "reversal":
        return reversal_approach(design, reference, input, output)
    if word == "loading":
        return 0.0
    expected = (f"--approach {text[:40]}: expected reversal, loading, or a voltage from 0 V "
                f"to the stack's maximum of {design.stack.max_voltage:g} V")
    try:
        volts = quantity(text, "voltage", "--approach")
    except DesignError:
        raise DesignError(expected) from None
    if not 0 <= volts <= design.stack.max_voltage:
        raise DesignError(expected)
    return volts


def _hysteresis_json(runs, start: float | None, compensate: bool) -> dict:  # noqa: ANN001
    from cellact.analysis.closed_loop import tracking_error

    def one(r) -> dict:  # noqa: ANN001
        e = tracking_error(r)
        return {"after_s": e.after_s, "rms_m": e.rms, "max_m": e.max, "final_m": e.final}

    return {"approach_v": start, "compensated": compensate,
            "tracking_error": {"uncompensated": one(runs[False]),
                               "compensated": one(runs[True])}}


def _db(text: str) -> float:
    t = text.strip().lower().removesuffix("db").strip()
    try:
        value = float(t) if len(t) < 40 else math.nan
    except ValueError:
        value = math.nan
    if not 0 < value < 100:
        raise DesignError(f"--gm {text[:40]!r}: expected a gain margin in dB above 0 and below "
                          "100, e.g. \"14 dB\"")
    return value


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
    force: ForceOpt = False, max_memory: MaxMemoryOpt = "2 GiB", max_time: MaxTimeOpt = "1 h",
) -> None:
    """Drive the loaded actuator at resonance with a phase-locked loop while the wing mass
    changes, beside a drive at the fixed starting resonance. Without a FILE: the flapping
    wing."""
    from cellact.analysis.budget import time_simulation
    from cellact.analysis.closed_loop import resonant_drive
    from cellact.outputs import FIGURE_SUFFIXES, Outputs
    from cellact.plots.control import resonance_figure
    from cellact.report.tables import Table

    with Outputs(design_inputs(file), force) as tx:
        figure_t = tx.file(figure, "--figure", FIGURE_SUFFIXES)
        design = read_design(file, set_, LOOP_DESIGN)
        if design.load is None or not hasattr(design.load, "wing_mass"):
            raise DesignError("resonate: the design needs a flapping_wing load (see "
                              "examples/flapping_wing.toml)")
        new_mass = (2 * design.load.wing_mass if wing_mass is None
                    else quantity(wing_mass, "mass", "--wing-mass"))
        length = quantity(duration, "time", "--duration")
        level = quantity(amplitude, "voltage", "--amplitude")
        bias = design.stack.max_voltage / 2
        check_drive(design, bias - abs(level), bias + abs(level),
                    f"--amplitude {amplitude} about {bias:g} V")
        check_budget(time_simulation(length, 500.0, 2 * design.chain.units + 2, 2,
                                     linear=True, max_frequency=100.0), max_memory, max_time)
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        from cellact.cli.common import err

        with Progress(TextColumn("resonate"), BarColumn(), TextColumn("{task.description}"),
                      TimeElapsedColumn(), console=err, transient=True,
                      disable=not err.is_terminal) as bar:
            task = bar.add_task("", total=length)
            rd = resonant_drive(design, length, level, new_mass, sample_rate=500.0,
                                progress=lambda done, planned: bar.update(
                                    task, completed=done, total=planned,
                                    description=f"{done:.0f} s of {planned:.0f} s"))
        if figure_t is not None:
            tx.save_figure(figure_t, resonance_figure(rd))
    ratio = rd.amplitude / rd.fixed_amplitude if rd.fixed_amplitude > 0 else math.inf
    if json:
        print_json({"natural_frequency_hz": list(rd.natural_frequency_hz),
                    "change_time_s": rd.change_time,
                    "tracking_frequency_hz": {"start": float(rd.frequency_hz[0]),
                                              "at_change": float(rd.frequency_hz[
                                                  rd.time.searchsorted(rd.change_time)]),
                                              "end": float(rd.frequency_hz[-1])},
                    "amplitude_m": rd.amplitude, "fixed_frequency_amplitude_m": rd.fixed_amplitude,
                    "amplification": ratio, "settled": rd.settled, "duration_s": float(rd.time[-1]),
                    "linear_model_amplitude_m": rd.linear_amplitude})
    else:
        print_table(Table("Resonant drive (PLL) against a fixed frequency", ("", "value"), (
            ("first mode before / after the change",
             f"{rd.natural_frequency_hz[0]:.4g} Hz / {rd.natural_frequency_hz[1]:.4g} Hz"),
            ("PLL frequency at the end", f"{rd.frequency_hz[-1]:.4g} Hz"),
            ("stroke amplitude at the end, PLL", f"{rd.amplitude * 1e3:.4g} mm"),
            ("stroke amplitude at the end, fixed", f"{rd.fixed_amplitude * 1e3:.4g} mm"),
            ("amplification", f"{ratio:.3g}x"),
            ("steady amplitude, linear model at the final frequency",
             f"{rd.linear_amplitude * 1e3:.4g} mm"),
            ("run", f"{rd.time[-1]:.4g} s, " + ("settled (amplitude within 1 %)" if rd.settled
                                                else "not settled: still changing")),
        )))
