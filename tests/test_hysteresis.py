"""The stack's hysteresis and creep (docs/hysteresis.md): the operator against hand-worked
cases, the creep law, the fit, fit-hysteresis on real files, simulate and the servo with
the hysteresis in the loop."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import cellact.dynamics.hysteresis as hyst
from cellact import designs
from cellact.analysis.closed_loop import reversal_approach, servo_step, tracking_error
from cellact.analysis.hysteresis_fit import (
    fit_hysteresis,
    hysteresis_fraction,
    synthetic_hysteresis,
    synthetic_loop,
)
from cellact.analysis.signals import sine
from cellact.analysis.simulate import simulate
from cellact.design.compensator import parse_compensator
from cellact.design.file import load_design
from cellact.design.hysteresis import StackHysteresis
from cellact.dynamics.hysteresis import (
    CreepOperator,
    PIOperator,
    inverse_parameters,
    loop_width,
    stack_transducer,
)
from cellact.errors import DataError, ModelError

WING = designs.load("flapping_wing")
PROTOTYPE = designs.paper_prototype()
#: The compensator `servo flapping_wing --design` designs (1 Hz, 14 dB, 45 deg), fixed here
#: so that the test does not design it again.
DESIGNED = "12362.36895281/s * 1/(0.05305165*s + 1)"


def _with(design, hysteresis):
    return dataclasses.replace(design, stack=dataclasses.replace(design.stack,
                                                                 hysteresis=hysteresis))


def _identity(design):
    """One operator of threshold 0 and weight β: V_eff = V exactly."""
    return _with(design, StackHysteresis(thresholds=(0.0,),
                                         weights=(design.stack.displacement_per_volt,)))


def _sequential(v, r, z):
    out = []
    for x in v:
        z = np.minimum(np.maximum(z, x - r), x + r)
        out.append(z.copy())
    return np.array(out)


def test_play_scan_is_the_sequential_recursion_bit_for_bit(monkeypatch):
    rng = np.random.default_rng(3)
    v = np.cumsum(rng.normal(size=1000))
    r = np.array([0.0, 0.5, 1.0, 4.0])
    z0 = np.array([0.0, 0.3, -0.2, 1.0])
    monkeypatch.setattr(hyst, "CHUNK", 97)  # many chunk boundaries
    assert np.array_equal(hyst.play(v, r, z0), _sequential(v, r, z0))


def test_inverse_parameters_by_hand():
    # r = (0, 1), w = (1, 1): S = (1, 2); r'_1 = w_0 (r_1 - r_0) = 1; w'_1 = -1/(2*1)
    r_inv, w_inv = inverse_parameters([0.0, 1.0], [1.0, 1.0])
    np.testing.assert_allclose(r_inv, [0.0, 1.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(w_inv, [1.0, -0.5], rtol=0, atol=1e-15)
    # slope of the inverse past the last breakpoint is 1/S_last
    assert w_inv.sum() == pytest.approx(1 / 2, rel=1e-15)


def test_initial_state_is_the_loading_curve_and_invert_is_exact():
    op = PIOperator(np.array([0.0, 10.0, 20.0]), np.array([1.0, 0.5, 0.25]))
    z = op.initial_state(15.0)
    np.testing.assert_allclose(z, [15.0, 5.0, 0.0], rtol=0, atol=0)
    state = op.states(np.array([0.0, 30.0, 12.0]))[-1]
    v = op.invert(7.0, state)
    assert op.output(op.step(state, v)) == pytest.approx(7.0, rel=0, abs=1e-12)
    with pytest.raises(ModelError, match="not invertible"):
        PIOperator(np.array([0.0, 1.0]), np.array([1.0, -1.0])).inverse()


def test_bad_operators_are_refused():
    with pytest.raises(ModelError, match="0 first"):
        PIOperator(np.array([1.0, 2.0]), np.array([1.0, 1.0]))
    with pytest.raises(ModelError, match="one length"):
        PIOperator(np.array([0.0, 1.0]), np.array([1.0]))


def test_creep_step_response_is_the_log_law():
    creep = CreepOperator(0.01, 0.1, 100.0)
    t = np.geomspace(1e-4, 100.0, 200)
    # docstring of CreepOperator: within 5e-4 of log10(1 + t/t0) up to the horizon
    np.testing.assert_allclose(creep.step_response(t), np.log10(1 + t / 0.1), rtol=0,
                               atol=5e-4)
    # sampled: a step of 2 (first-order hold over the first interval of 1 ms)
    grid = np.linspace(0.0, 100.0, 100_001)
    y = np.full_like(grid, 2.0)
    y[0] = 0.0
    yc = creep(grid, y)
    assert yc[0] == 0.0
    assert yc[-1] == pytest.approx(0.01 * 2 * math.log10(1 + 100.0 / 0.1), rel=1e-3)


def test_creep_is_causal_and_the_same_on_uneven_grids():
    creep = CreepOperator(0.02, 0.05, 10.0)
    t = np.linspace(0.0, 10.0, 2001)
    y = np.sin(t) ** 2
    base = creep(t, y)
    later = y.copy()
    later[1500:] += 5.0
    np.testing.assert_array_equal(creep(t, later)[:1500], base[:1500])
    uneven = np.sort(np.r_[t, 0.5 * (t[1:] + t[:-1])[::7]])
    on_uneven = creep(uneven, np.sin(uneven) ** 2)
    # the first-order hold is exact for y linear between samples; y = sin² is not: the
    # difference is of the interpolation error, (h²/8) max|y''| = 1.25e-6 * 2 at h = 5 ms
    np.testing.assert_allclose(np.interp(t, uneven, on_uneven), base, rtol=0, atol=3e-8)


def test_synthetic_loop_has_the_fraction_and_the_free_stroke():
    h = synthetic_hysteresis(12e-6, 150.0, 0.12)
    op = PIOperator.from_hysteresis(h)
    width, stroke = loop_width(op, 0.0, 150.0)
    assert width / stroke == pytest.approx(0.12, rel=1e-9)
    assert op(np.array([0.0, 150.0]))[-1] == pytest.approx(12e-6, rel=1e-12)
    assert stack_transducer(PROTOTYPE.stack) is None
    assert stack_transducer(_with(PROTOTYPE, h).stack).beta == PROTOTYPE.stack.displacement_per_volt


def test_fit_recovers_a_noiseless_loop_exactly():
    h = synthetic_hysteresis(12e-6, 150.0, 0.12)
    v, y = synthetic_loop(h, 150.0)
    fit = fit_hysteresis(v, y + 2e-6)
    np.testing.assert_allclose(fit.hysteresis.thresholds, h.thresholds, rtol=1e-12)
    np.testing.assert_allclose(fit.hysteresis.weights, h.weights, rtol=1e-6)
    assert fit.offset == pytest.approx(2e-6, rel=1e-6)
    assert fit.fraction == pytest.approx(0.12, abs=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fit_recovers_a_noisy_12_percent_loop(seed):
    """Noise of 0.5 % of the stroke on 800 samples: the fraction comes back within 0.01
    (1 point of stroke; five seeds spread by 0.005), the residual is the noise."""
    h = synthetic_hysteresis(12e-6, 150.0, 0.12)
    v, y = synthetic_loop(h, 150.0, noise=0.005, seed=seed)
    fit = fit_hysteresis(v, y)
    assert fit.fraction == pytest.approx(0.12, abs=0.01)
    assert fit.relative_residual == pytest.approx(0.005, rel=0.15)
    assert hysteresis_fraction(fit.hysteresis, 0.0, 150.0) == fit.fraction


@pytest.mark.parametrize(("v", "y", "message"), [
    (np.linspace(0, 1, 5), np.linspace(0, 1, 5), "5 samples; expected at least 16"),
    (np.ones(40), np.linspace(0, 1, 40), "does not change"),
    (np.r_[np.linspace(0, 1, 39), np.nan], np.linspace(0, 1, 40), "sample 40 is not a finite"),
    (np.linspace(0, 100, 40), -np.linspace(0, 1e-5, 40), "does not rise with the voltage"),
])
def test_fit_refuses_bad_loops(v, y, message):
    with pytest.raises(DataError, match=message):
        fit_hysteresis(v, y)


def _write_loop(path, noise=0.003):
    h = synthetic_hysteresis(12e-6, 150.0, 0.12)
    v, y = synthetic_loop(h, 150.0, noise=noise)
    rows = "\n".join(f"{a:.6g},{b * 1e6:.6g},{i * 0.01:.4g}" for i, (a, b) in
                     enumerate(zip(v, y, strict=True)))
    path.write_text("voltage [V],displacement [um],time [s]\n" + rows + "\n")
    return path


def test_cli_fit_hysteresis_writes_the_design(cli, tmp_path):
    data = _write_loop(tmp_path / "loop.csv")
    out = tmp_path / "wing.toml"
    run = cli("fit-hysteresis", str(data), "flapping_wing", "-o", str(out), "--figure",
              str(tmp_path / "loop.png"))
    assert run.code == 0, run.stderr
    assert "hysteresis 12" in run.stdout and "written" in run.stdout
    h = load_design(out).stack.hysteresis
    assert h is not None and len(h.thresholds) == 8
    assert (tmp_path / "loop.png").stat().st_size > 0
    again = cli("fit-hysteresis", str(data), "flapping_wing", "-o", str(out))
    assert again.code == 2 and "exists" in again.stderr
    assert len(again.stderr.strip().splitlines()) == 1
    as_json = json.loads(cli("fit-hysteresis", str(data), "--json", "--thresholds", "6").stdout)
    assert len(as_json["weights_m_per_v"]) == 6
    assert as_json["hysteresis_fraction"] == pytest.approx(0.12, abs=0.01)


@pytest.mark.parametrize(("text", "args", "message"), [
    ("voltage,displacement [um]\n1,2\n", (), "has no unit"),
    ("voltage [kg],displacement [um]\n1,2\n", (), "expected a unit of a voltage"),
    ("voltage [V],displacement [um]\n1,x\n", (), "'x' is not a number"),
    ("voltage [V],displacement [um]\n1,2,3\n", (), "line 2 has 3 values"),
    ("voltage [V],displacement [um]\n1,2\n", (), "1 sample; expected at least 16"),
    ("voltage [V],displacement [um]\n1,inf\n", (), "not a finite number"),
    ("voltage [V]\n", (), "expected a header row and data rows"),
    ("a [V],b [um]\n1,2\n", (), "cannot tell which column is the voltage"),
    ("voltage [V],displacement [um]\n1,2\n", ("--voltage-column", "drive"), "no column 'drive'"),
    ("voltage [V],displacement [um]\n1,2\n", ("--thresholds", "0"), "expected 1 to 64"),
])
def test_cli_fit_hysteresis_bad_input(cli, tmp_path, text, args, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    run = cli("fit-hysteresis", str(path), *args)
    assert run.code == 2
    assert message in run.stderr and len(run.stderr.strip().splitlines()) == 1


def test_cli_fit_hysteresis_missing_file(cli, tmp_path):
    run = cli("fit-hysteresis", str(tmp_path / "none.csv"))
    assert run.code == 2 and "cannot read it" in run.stderr


def test_simulate_with_identity_hysteresis_is_the_plain_run():
    sig = sine(20.0, 5.0, offset=25.0)
    plain = simulate(PROTOTYPE, sig, 0.1, 2000.0, linear=False)
    ident = simulate(_identity(PROTOTYPE), sig, 0.1, 2000.0, linear=False)
    np.testing.assert_allclose(ident.effective_voltage, ident.voltage, rtol=0, atol=1e-12)
    # V_eff is interpolated linearly on the 0.5 ms grid: (ωh)²/8 = 3e-5 of the amplitude
    scale = float(np.max(np.abs(plain.nonlinear["output"])))
    np.testing.assert_allclose(ident.nonlinear["output"], plain.nonlinear["output"], rtol=0,
                               atol=1e-4 * scale)
    assert plain.effective_voltage is None
    assert "effective_voltage" in ident.to_dataset()


@pytest.fixture(scope="module")
def wing12():
    return _with(WING, synthetic_hysteresis(WING.stack.free_displacement,
                                            WING.stack.max_voltage, 0.12))


def test_servo_with_identity_hysteresis_is_the_plain_run():
    c = [parse_compensator(DESIGNED)]
    plain = servo_step(WING, c, 1e-4, 0.6, input="force", output="load_1")
    ident = servo_step(_identity(WING), c, 1e-4, 0.6, input="force", output="load_1",
                       compensate=True)
    # two integrators (odeint, stepped LSODA) at rtol 1e-7: 1e-4 of the step
    np.testing.assert_allclose(ident.output, plain.output, rtol=0, atol=1e-4 * 1e-4)
    assert ident.hysteresis and not plain.hysteresis


def test_servo_compensation_removes_most_of_the_tracking_error(wing12):
    """The synthetic 12 % loop on the flapping wing, a 0.1 mm step that starts on a
    reversal: the inverse feedforward cuts the RMS error after the linear settling time by
    more than 4x (measured 7x) and brings the run within 3 % of the step of the loop
    without hysteresis (the remainder: the bias's effective voltage, 67.9 V, not 75 V)."""
    c = [parse_compensator(DESIGNED)]
    start = reversal_approach(wing12, 1e-4, "force", "load_1")
    assert start == wing12.stack.max_voltage
    runs = {comp: servo_step(wing12, c, 1e-4, 1.0, input="force", output="load_1",
                             compensate=comp, approach=start) for comp in (False, True)}
    plain = servo_step(WING, c, 1e-4, 1.0, input="force", output="load_1")
    e_off, e_on = (tracking_error(runs[k]) for k in (False, True))
    assert e_on.rms < 0.25 * e_off.rms
    assert e_on.max < 0.5 * e_off.max
    assert np.max(np.abs(runs[True].output - plain.output)) < 0.03 * 1e-4
    assert np.max(np.abs(runs[False].output - plain.output)) > 0.1 * 1e-4


def test_cli_servo_prints_both_tracking_errors(cli, tmp_path, wing12):
    from cellact.design.file import dumps_design

    path = tmp_path / "wing12.toml"
    path.write_text(dumps_design(dataclasses.replace(
        wing12, servo=dataclasses.replace(WING.servo, compensator=DESIGNED))))
    run = cli("servo", str(path), "--json", "--compensate")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)["nonlinear"]["hysteresis"]
    errors = data["tracking_error"]
    assert data["compensated"] and data["approach_v"] == 150.0
    assert errors["compensated"]["rms_m"] < 0.25 * errors["uncompensated"]["rms_m"]
    bad = cli("servo", str(path), "--approach", "200 V")
    assert bad.code == 2 and "expected reversal, loading, or a voltage" in bad.stderr


def test_transducer_step_creeps_by_the_log_law():
    h = dataclasses.replace(synthetic_hysteresis(12e-6, 150.0, 0.12), creep=0.01,
                            creep_time=0.1)
    tr = stack_transducer(_with(PROTOTYPE, h).stack)
    t = np.linspace(0.0, 10.0, 10_001)
    v = np.full_like(t, 100.0)
    v[0] = 0.0
    y0 = float(PIOperator.from_hysteresis(h)(np.array([100.0]))[0])
    v_eff = tr.effective_voltage(t, v)
    # the step is spread over the first 1 ms interval (first-order hold): compare late
    expected = y0 * (1 + 0.01 * np.log10(1 + t / 0.1)) / tr.beta
    np.testing.assert_allclose(v_eff[100:], expected[100:], rtol=2e-4)


def test_servo_compensation_also_cancels_creep(wing12):
    """The inverse feedforward subtracts the creep modes' state (eq. H9), so the
    compensated step with 1 %/decade creep is the compensated step without creep, to the
    integrators' tolerance."""
    c = [parse_compensator(DESIGNED)]
    creeping = _with(wing12, dataclasses.replace(wing12.stack.hysteresis, creep=0.01))
    with_creep = servo_step(creeping, c, 1e-4, 0.6, input="force", output="load_1",
                            compensate=True, approach=150.0)
    without = servo_step(wing12, c, 1e-4, 0.6, input="force", output="load_1",
                         compensate=True, approach=150.0)
    np.testing.assert_allclose(with_creep.output, without.output, rtol=0, atol=1e-3 * 1e-4)
    assert np.max(np.abs(with_creep.voltage - without.voltage)) > 0.01  # it did compensate


def test_loop_energy_is_the_area_times_the_blocked_force_per_volt():
    from cellact.dynamics.hysteresis import loop_energy, one_sided_loop_area

    h = synthetic_hysteresis(12e-6, 150.0, 0.12)
    area = one_sided_loop_area(PIOperator.from_hysteresis(h), 150.0)
    stack = PROTOTYPE.stack
    assert loop_energy(area, stack) == pytest.approx(
        stack.blocked_force / stack.max_voltage * area, rel=1e-12)
