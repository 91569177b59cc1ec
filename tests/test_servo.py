"""Compensators, loop analysis, design, and the closed loops on the nonlinear model."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from cellact import designs
from cellact.analysis.closed_loop import resonant_drive, servo_step
from cellact.analysis.servo import analyze_loop, design_compensator, step_metrics
from cellact.design.compensator import PAPER_COMPENSATOR, Rational, parse_compensator
from cellact.design.paths import with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import DesignError, ModelError

WING = designs.flapping_wing()


def test_paper_compensator_parses_to_eqs_17_19():
    c = parse_compensator(PAPER_COMPENSATOR)
    ref = control.tf([30, 1], [1, 0, 0, 0, 0]) * control.tf([1e9], [1]) / control.tf(
        np.polymul(np.polymul([0.006, 1], [0.006, 1]), [0.006, 1]), [1])
    for w in (0.1, 10.0, 300.0):
        assert complex(c(1j * w)) == pytest.approx(complex(ref(1j * w)), rel=1e-12)


@pytest.mark.parametrize(
    ("text", "value_at_2"),
    [("s/(s+1)", 2 / 3), ("2*s/(s+1)", 4 / 3), ("(s+1)^2/(s^3+1)", 9 / 9), ("-s**2/(s^2+4)", -0.5),
     ("1e3/(1e-3*s + 1)", 1e3 / 1.002), ("s^-1", 0.5), ("((s))/(2*(s+2))", 0.25)],
)
def test_compensator_expressions(text, value_at_2):
    assert complex(parse_compensator(text)(2.0)).real == pytest.approx(value_at_2, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "message"),
    [("(s+1", "the expression ends too soon"), ("s^1.5", "the exponent must be a whole number"),
     ("2*x", "unexpected 'x' at character 3"), ("", "the expression is empty"),
     ("1/(s-s)", "division by zero"), ("s^2+1", "improper"), ("3 4", "unexpected '4'"),
     ("__import__('os')", "unexpected '_'"), ("s)", "unexpected ')'")],
)
def test_bad_compensators(text, message):
    import re

    with pytest.raises(DesignError, match=re.escape(message)):
        parse_compensator(text)


@pytest.mark.parametrize("c_text", ["200*(0.05*s + 1)/(s*(0.005*s + 1))", "50/(s*(0.01*s+1)^2)"])
def test_margins_agree_with_python_control(c_text):
    """On a plant with one gain and one phase crossover both tools define the margins."""
    model = linearize(designs.load("paper_prototype", ["damping.ratio=0.3"]))
    c = parse_compensator(c_text)
    ours = analyze_loop(model, c, "voltage", "output")
    p = model.to_control(("voltage",), ("output",))
    loop = control.tf(c.num, c.den) * p
    gm, pm, wcg, wcp = control.margin(loop)
    if math.isfinite(gm):
        assert ours.min_gain_margin_db == pytest.approx(20 * math.log10(gm), abs=1e-3)
    assert ours.min_phase_margin_deg == pytest.approx(pm, abs=1e-3)
    assert ours.crossover_hz[0] == pytest.approx(wcp / (2 * math.pi), rel=1e-5)


def test_step_metrics_agree_with_python_control():
    sys = control.tf([100.0], [1.0, 8.0, 100.0])  # ζ = 0.4, ω = 10 rad/s
    t = np.linspace(0, 6, 60001)
    y = np.asarray(control.step_response(sys, T=t).outputs).ravel()
    ours = step_metrics(t, y)
    ref = control.step_info(sys, T=t, SettlingTimeThreshold=0.02,
                            RiseTimeLimits=(0.1, 0.9))
    assert ours.rise_time_s == pytest.approx(ref["RiseTime"], rel=1e-3)
    assert ours.settling_time_s == pytest.approx(ref["SettlingTime"], rel=1e-3)
    assert ours.overshoot == pytest.approx(ref["Overshoot"] / 100, rel=1e-4)


def test_paper_compensator_verdict():
    """Evaluated honestly on the model: the closed loop's poles decide (both formulations)."""
    for name in ("derived", "paper"):
        r = analyze_loop(linearize(WING, name), parse_compensator(PAPER_COMPENSATOR),
                         "force", "load_1")
        assert not r.stable and r.step is None
        assert max(r.closed_loop_poles.real) > 0
        assert r.sign == -1  # f0 pushes the corners apart: the output falls


@pytest.fixture(scope="module")
def designed():
    variants = [WING, with_values(WING, {"load.wing_mass": 0.225e-3}),
                with_values(WING, {"load.wing_mass": 0.9e-3})]
    models = [linearize(d, bias_voltage=75.0) for d in variants]
    return design_compensator(models, 1.0, 14.0, 45.0, "force", "load_1")


def test_designed_compensator_meets_its_margins(designed):
    factors, results = designed
    assert len(results) == 3
    for r in results:
        assert r.stable and np.max(r.closed_loop_poles.real) < 0
        assert r.min_gain_margin_db >= 14.0 and r.min_phase_margin_deg >= 45.0
        assert r.crossover_hz[0] == pytest.approx(1.0, rel=0.05)
        assert r.step is not None and r.step.overshoot < 0.1
    # the same numbers from python-control's closed loop
    c = Rational(np.array([1.0]), np.array([1.0]))
    for f in factors:
        c = c * f
    p = linearize(WING, bias_voltage=75.0).to_control(("force",), ("load_1",))
    closed = control.feedback(-control.tf(c.num, c.den) * p, 1)
    assert np.all(np.real(control.poles(closed)) < 0)


def test_impossible_design_says_so():
    with pytest.raises(ModelError, match="no integrator/lead/roll-off/notch compensator found"):
        design_compensator([linearize(WING, bias_voltage=75.0)], 10.0, 14.0, 45.0, "force",
                           "load_1")


def test_nonlinear_servo_small_step_equals_linear(designed):
    run = servo_step(WING, designed[0], 1e-4, 1.5, input="force", output="load_1")
    assert run.saturated_fraction == 0 and run.warnings == ()
    assert run.step.rise_time_s == pytest.approx(run.linear_step.rise_time_s, rel=0.02)
    assert np.max(np.abs(run.output - run.linear_output)) < 0.02 * 1e-4


def test_saturation_is_reported(designed):
    run = servo_step(WING, designed[0], 3e-3, 1.0, input="force", output="load_1")
    assert run.saturated_fraction > 0.1
    assert "saturated" in run.warnings[0] and "do not hold" in run.warnings[0]
    assert np.all((run.voltage >= 0) & (run.voltage <= 150))


def test_pll_tracks_the_first_mode():
    rd = resonant_drive(designs.load("flapping_wing", ["damping.ratio=0.05"]), 12.0, 0.5,
                        0.9e-3, sample_rate=250.0)
    assert rd.frequency_hz[0] == pytest.approx(rd.natural_frequency_hz[0])
    assert rd.frequency_hz[-1] == pytest.approx(rd.natural_frequency_hz[1], rel=0.03)
    assert rd.amplitude > rd.fixed_amplitude


def test_cli_servo_json(cli):
    import json

    run = cli("servo", "flapping_wing", "--json")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)
    for key in ("stable", "gain_margins_db", "phase_margins_deg", "crossover_hz", "step"):
        assert key in data
    assert data["stable"] is False and data["step"] is None
    run = cli("servo", "flapping_wing", "--design", "--bandwidth", "1 Hz", "--json")
    data = json.loads(run.stdout)
    assert data["stable"] is True
    assert set(data["step"]) >= {"rise_time_s", "settling_time_s", "overshoot"}
    assert min(data["gain_margins_db"]) >= 14 and min(data["phase_margins_deg"]) >= 45


@pytest.mark.parametrize(
    ("args", "message"),
    [(["servo", "--compensator", "s^2"], "improper"),
     (["servo", "--compensator", "1/s", "--design"], "either --compensator or --design"),
     (["servo", "flapping_wing", "--design", "--gm", "lots"], "expected a gain margin in dB"),
     (["servo", "paper_prototype", "--output", "load_1"], "no such load coordinate"),
     (["resonate", "paper_prototype"], "needs a flapping_wing load")],
)
def test_bad_control_input(cli, args, message):
    run = cli(*args)
    assert run.code == 2 and message in run.stderr and len(run.stderr.strip().splitlines()) == 1
