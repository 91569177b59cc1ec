"""Report section: wing-position servo (Sec. V-C): the file's (or the paper's) compensator
evaluated on the model, and one designed for it."""

from __future__ import annotations

import html
import math
from functools import reduce

from cellact.analysis.closed_loop import servo_step
from cellact.analysis.frequency import log_grid
from cellact.analysis.servo import DEFINITIONS, analyze_loop, design_compensator, loop_response
from cellact.design.compensator import PAPER_COMPENSATOR, parse_compensator
from cellact.design.load import FlappingWingLoad
from cellact.design.paths import with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import ModelError
from cellact.plots.control import loop_figure, servo_figure
from cellact.report.builder import Context, Plot, Section, Sub, symbols_html
from cellact.report.tables import Table, compensator_factors, compensator_table, hz, show
from cellact.units import format_number

TITLE = "Wing-position servo"
BANDWIDTH_HZ, GM_DB, PM_DEG = 1.0, 14.0, 45.0
PAPER_CLAIMS = {"gain_margin_db": 14.0, "phase_margin_deg": 45.0, "rise_time_s": 0.070,
                "settling_time_s": 0.150}
STEP = 1e-4  # m


def _row(label: str, r) -> tuple[str, ...]:  # noqa: ANN001
    s = r.step
    return (label, "yes" if r.stable else "no",
            ", ".join(f"{format_number(g, 3, 'dB')} at {hz(f, 3)}" for g, f in
                      zip(r.gain_margins_db, r.phase_crossover_hz, strict=True)) or "none",
            ", ".join(f"{format_number(p, 3, '°')} at {hz(f, 3)}" for p, f in
                      zip(r.phase_margins_deg, r.crossover_hz, strict=True)) or "none",
            "—" if s is None else show(s.rise_time_s, "time", 3),
            "—" if s is None else show(s.settling_time_s, "time", 3))


def build(context: Context) -> Section:  # noqa: C901 - one narrative, in order
    """The given compensator evaluated on the model, and a compensator designed for it."""
    section = Section("servo", TITLE)
    design = context.design
    if not isinstance(design.load, FlappingWingLoad):
        section.reason = "the wing-position servo is made for a flapping-wing load"
        return section
    paper = design.reference == "paper-flapping-wing"
    servo = design.servo
    text = servo.compensator if servo is not None else PAPER_COMPENSATOR if paper else None
    is_papers = paper and text == PAPER_COMPENSATOR
    name = "the paper's G_c" if is_papers else "the design file's C(s)"
    plant_in = servo.input if servo is not None else "force"
    plant_out = (servo.output if servo is not None and servo.output else "load_1")
    out_words = ("the wing position" if plant_out == "load_1" else
                 f"load mass {plant_out[5:]}" if plant_out.startswith("load_") else
                 "the output Δr4")
    bias = design.stack.max_voltage / 2
    rows: list[tuple[str, ...]] = []
    if paper:
        rows.append(("the paper's claim", "yes", format_number(PAPER_CLAIMS["gain_margin_db"],
                                                               3, "dB"),
                     format_number(PAPER_CLAIMS["phase_margin_deg"], 3, "°"),
                     "~" + show(PAPER_CLAIMS["rise_time_s"], "time", 3),
                     "~" + show(PAPER_CLAIMS["settling_time_s"], "time", 3)))
    summary: dict[str, object] = {"definitions": DEFINITIONS,
                                  "loop": {"input": plant_in, "output": plant_out}}
    if paper:
        summary["paper_claims"] = PAPER_CLAIMS
    grid = log_grid(0.01, 1000.0, 3000)
    section.blocks.append(
        f"<p>The loop is {out_words} over the {'force f0' if plant_in == 'force' else 'voltage'}"
        f" (the paper's Y<sub>p</sub>/F<sub>0</sub>), about a bias of "
        f"{show(bias, 'voltage')}, closed with negative feedback (the compensator takes the "
        "sign of the plant's static gain).</p>")
    given_plot = None
    if text is not None:
        given = parse_compensator(text)
        gain, integrators, _, _ = compensator_factors(given)
        section.blocks.append(Sub(f"{name[0].upper()}{name[1:]}"))
        results = {}
        for formulation in ("derived", "paper"):
            model = linearize(design, formulation, bias if formulation == "derived" else 0.0)
            r = analyze_loop(model, given, plant_in, plant_out)
            results[formulation] = r
            rows.append(_row(f"{name}, {formulation} formulation", r))
            if formulation == "derived":
                given_plot = Plot("paper_loop" if is_papers else "given_loop",
                                  f"{name[0].upper()}{name[1:]} on the derived model: Bode plot "
                                  "of the loop with its gain (green) and phase (red) "
                                  "crossovers, and its Nyquist plot.",
                                  loop_figure(grid, loop_response(model, given, grid, plant_in,
                                                                  plant_out), r, name))
            summary[f"{'paper' if is_papers else 'given'}_compensator_{formulation}"] = {
                "stable": r.stable, "gain_margins_db": list(r.gain_margins_db),
                "phase_margins_deg": list(r.phase_margins_deg),
                "crossover_hz": list(r.crossover_hz),
                "max_pole_real": float(max(r.closed_loop_poles.real))}
        d = results["derived"]
        verdict = ("stable" if d.stable else "unstable: a closed-loop pole lies in the right "
                   "half plane")
        low_phase = -90 * integrators
        section.blocks.append(
            f"<p>{symbols_html(name[0].upper() + name[1:])}"
            + (" (eqs. 17-19)" if is_papers else "")
            + f" has {integrators} integrator(s)"
            + (f": its loop's phase starts near {format_number(low_phase, 3, '°')} at low "
               "frequency" if integrators else "")
            + f". On the derived model the closed loop is {verdict}"
            + (f"; the smallest gain margin is {format_number(d.min_gain_margin_db, 3, 'dB')}"
               if math.isfinite(d.min_gain_margin_db) else "") + ".</p>")
        section.blocks.append(compensator_table(given, f"{name[0].upper()}{name[1:]}, factored"))
        if given_plot is not None:
            section.blocks.append(given_plot)
    variants = [design, with_values(design, {"load.wing_mass": design.load.wing_mass / 2}),
                with_values(design, {"load.wing_mass": 2 * design.load.wing_mass})]
    section.blocks.append(Sub("A compensator designed on the model"))
    try:
        factors, results_d = design_compensator(
            [linearize(d, bias_voltage=bias) for d in variants], BANDWIDTH_HZ, GM_DB, PM_DEG,
            plant_in, plant_out)
    except ModelError as exc:
        section.blocks.append(f"<p class='warn'>Design: {html.escape(str(exc))}</p>")
        factors, results_d = None, []
    for label, r in zip(("designed, nominal", "designed, wing mass halved",
                         "designed, wing mass doubled"), results_d, strict=False):
        rows.append(_row(label, r))
    if factors is not None:
        damping = design.damping
        damping_words = (f"{format_number(100 * damping.ratio, 3, '%')} modal damping"
                         if damping.model == "modal" else f"{damping.model} damping")
        rise = results_d[0].step.rise_time_s if results_d[0].step is not None else None
        section.blocks.append(
            f"<p>The designed compensator (integrator, lead, roll-off, notches as needed) puts "
            f"the crossover at {hz(BANDWIDTH_HZ)} and keeps {format_number(GM_DB, 3, 'dB')} "
            f"and {format_number(PM_DEG, 3, '°')} on the nominal plant and with the wing mass "
            f"halved and doubled. With the model's {damping_words}, the wing resonance limits "
            "the gain margin at higher bandwidths; more damping in the real flexures (Sec. V-D: "
            "coat them with lossy polymer) or phase stabilisation tuned to a known load would "
            "allow a faster loop."
            + (f" Its rise time is {show(rise, 'time', 3)}, against the paper's "
               f"~{show(PAPER_CLAIMS['rise_time_s'], 'time', 3)}." if paper and rise else "")
            + "</p>")
        designed = reduce(lambda a, b: a * b, factors)
        section.blocks.append(compensator_table(designed, "The designed C(s), factored"))
        nominal = linearize(design, bias_voltage=bias)
        section.blocks.append(Plot(
            "designed_loop", "The designed compensator: Bode and Nyquist plots of the loop.",
            loop_figure(grid, loop_response(nominal, factors, grid, plant_in, plant_out),
                        results_d[0], "designed C(s)")))
    section.blocks.append(Sub("Margins and steps"))
    section.blocks.append(Table(
        "Margins at every crossover, stability from the closed-loop poles, step metrics",
        ("compensator / plant", "stable", "gain margins", "phase margins", "rise (10-90 %)",
         "settling (2 %)"), tuple(rows),
        note="; ".join(f"{k.replace('_', ' ')}: {v}" for k, v in DEFINITIONS.items())))
    if factors is not None:
        run = servo_step(design, factors, STEP, 1.5, input=plant_in, output=plant_out)
        for message in run.warnings:
            section.blocks.append(f"<p class='warn'>warning: {html.escape(message)}</p>")
        section.blocks.append(Plot(
            "servo_step", f"A {show(STEP, 'length')} step of {out_words} with the designed "
            "compensator: linear model against the nonlinear model with the stack's "
            f"{show(0.0, 'voltage')} to {show(design.stack.max_voltage, 'voltage')} limits.",
            servo_figure(results_d[0], run)))
        summary["designed"] = {
            "bandwidth_hz": BANDWIDTH_HZ,
            "plants": [{"stable": r.stable, "gain_margins_db": list(r.gain_margins_db),
                        "phase_margins_deg": list(r.phase_margins_deg),
                        "rise_time_s": None if r.step is None else r.step.rise_time_s,
                        "settling_time_s": None if r.step is None else r.step.settling_time_s}
                       for r in results_d],
            "nonlinear_saturated_fraction": run.saturated_fraction,
            "nonlinear_rise_time_s": None if run.step is None else run.step.rise_time_s}
    section.summary = summary
    return section
