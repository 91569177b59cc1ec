"""Report section: wing-position servo (Sec. V-C): the paper's compensator and a designed one."""

from __future__ import annotations

import html

from cellact.analysis.closed_loop import servo_step
from cellact.analysis.frequency import log_grid
from cellact.analysis.servo import DEFINITIONS, analyze_loop, design_compensator, loop_response
from cellact.design.compensator import PAPER_COMPENSATOR, parse_compensator
from cellact.design.load import FlappingWingLoad
from cellact.design.paths import with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import ModelError
from cellact.plots.control import loop_figure, servo_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.tables import Table

TITLE = "Wing-position servo"
BANDWIDTH_HZ, GM_DB, PM_DEG = 1.0, 14.0, 45.0
PAPER_CLAIMS = {"gain_margin_db": 14.0, "phase_margin_deg": 45.0, "rise_time_s": 0.070,
                "settling_time_s": 0.150}


def _row(label: str, r) -> tuple[str, ...]:  # noqa: ANN001
    s = r.step
    return (label, "yes" if r.stable else "no",
            ", ".join(f"{g:.3g} dB at {f:.3g} Hz" for g, f in
                      zip(r.gain_margins_db, r.phase_crossover_hz, strict=True)) or "none",
            ", ".join(f"{p:.3g}° at {f:.3g} Hz" for p, f in
                      zip(r.phase_margins_deg, r.crossover_hz, strict=True)) or "none",
            "—" if s is None else f"{s.rise_time_s * 1e3:.3g} ms",
            "—" if s is None else f"{s.settling_time_s * 1e3:.3g} ms")


def build(context: Context) -> Section:
    """The paper's G_c evaluated on the model, and a compensator designed for it."""
    section = Section("servo", TITLE)
    design = context.design
    if not isinstance(design.load, FlappingWingLoad):
        section.blocks.append("<p>Shown for a flapping-wing load (examples/flapping_wing.toml)."
                              "</p>")
        return section
    bias = design.stack.max_voltage / 2
    paper = parse_compensator(PAPER_COMPENSATOR)
    claim = ("paper's claim", "yes", f"{PAPER_CLAIMS['gain_margin_db']:g} dB", "45°",
             "~70 ms", "~150 ms")
    rows: list[tuple[str, ...]] = [claim]
    summary: dict[str, object] = {"paper_claims": PAPER_CLAIMS, "definitions": DEFINITIONS}
    grid = log_grid(0.01, 1000.0, 3000)
    for name in ("derived", "paper"):
        model = linearize(design, name, bias if name == "derived" else 0.0)
        r = analyze_loop(model, paper, "force", "load_1")
        rows.append(_row(f"paper's G_c, {name} formulation", r))
        if name == "derived":
            loop_plot = Plot("paper_loop", "The paper's compensator on the derived model: Bode "
                             "plot of the loop with its gain (green) and phase (red) crossovers, "
                             "and its Nyquist plot.",
                             loop_figure(grid, loop_response(model, paper, grid, "force",
                                                             "load_1"), r, "paper's G_c"))
        summary[f"paper_compensator_{name}"] = {
            "stable": r.stable, "gain_margins_db": list(r.gain_margins_db),
            "phase_margins_deg": list(r.phase_margins_deg), "crossover_hz": list(r.crossover_hz),
            "max_pole_real": float(max(r.closed_loop_poles.real))}
    section.blocks.append(
        f"<p>The loop is the wing position (load_1) over f<sub>0</sub>, the paper's "
        f"Y<sub>p</sub>/F<sub>0</sub>, about a bias of {bias:g} V, closed with negative feedback "
        "(the compensator takes the sign of the plant's static gain). The paper's compensator, "
        f"G<sub>c</sub> = {html.escape(PAPER_COMPENSATOR)} (eqs. 17-19), has four integrators: its "
        "loop has phase near -360° at low frequency, and on this model the wing resonance "
        "lifts |L| above 1 where the phase crosses -180°.</p>")
    variants = [design, with_values(design, {"load.wing_mass": design.load.wing_mass / 2}),
                with_values(design, {"load.wing_mass": 2 * design.load.wing_mass})]
    try:
        factors, results = design_compensator([linearize(d, bias_voltage=bias) for d in variants],
                                              BANDWIDTH_HZ, GM_DB, PM_DEG, "force", "load_1")
    except ModelError as exc:
        section.blocks.append(f"<p class='warn'>Design: {html.escape(str(exc))}</p>")
        factors, results = None, []
    for label, r in zip(("designed, nominal", "designed, wing mass halved",
                         "designed, wing mass doubled"), results, strict=False):
        rows.append(_row(label, r))
    section.blocks.append(loop_plot)
    section.blocks.append(Table(
        "Margins at every crossover, stability from the closed-loop poles, step metrics",
        ("compensator / plant", "stable", "gain margins", "phase margins", "rise (10-90 %)",
         "settling (2 %)"), tuple(rows),
        note="; ".join(f"{k}: {v}" for k, v in DEFINITIONS.items())))
    if factors is not None:
        section.blocks.append(
            f"<p>The designed compensator (integrator, lead, roll-off, notches as needed) puts "
            f"the crossover at {BANDWIDTH_HZ:g} Hz and keeps {GM_DB:g} dB and {PM_DEG:g}° on the "
            "nominal plant and with the wing mass halved and doubled. With the model's 1 % "
            "damping, higher bandwidths lose the gain margin at the wing resonance: the "
            "paper's 70 ms rise time needs the damping of the real flexures (Sec. V-D: coat "
            "them with lossy polymer) or phase stabilisation tuned to a known load.</p>")
        nominal = linearize(design, bias_voltage=bias)
        section.blocks.append(Plot(
            "designed_loop", "The designed compensator: Bode and Nyquist plots of the loop.",
            loop_figure(grid, loop_response(nominal, factors, grid, "force", "load_1"),
                        results[0], "designed C(s)")))
        run = servo_step(design, factors, 1e-4, 1.5, input="force", output="load_1")
        for message in run.warnings:
            section.blocks.append(f"<p class='warn'>warning: {html.escape(message)}</p>")
        section.blocks.append(Plot(
            "servo_step", "A 0.1 mm wing step with the designed compensator: linear model "
            "against the nonlinear model with the stack's "
            f"0-{design.stack.max_voltage:g} V limits.",
            servo_figure(results[0], run)))
        summary["designed"] = {
            "bandwidth_hz": BANDWIDTH_HZ,
            "plants": [{"stable": r.stable, "gain_margins_db": list(r.gain_margins_db),
                        "phase_margins_deg": list(r.phase_margins_deg),
                        "rise_time_s": None if r.step is None else r.step.rise_time_s,
                        "settling_time_s": None if r.step is None else r.step.settling_time_s}
                       for r in results],
            "nonlinear_saturated_fraction": run.saturated_fraction,
            "nonlinear_rise_time_s": None if run.step is None else run.step.rise_time_s}
    section.summary = summary
    return section
