"""Power and efficiency under a harmonic drive: energy balance by the port, by the state and
over a sampled period; the drag's fixed point; limits; the ``cellact power`` command and
the report section (docs/transducer.md, eqs. T10-T16)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cellact import designs
from cellact.analysis.power import (
    DESCRIBING_FACTOR,
    analyze_power,
    drive_power,
    load_terms,
    power_map,
)
from cellact.dynamics.electromechanics import electrical_port, port_matrices
from cellact.dynamics.formulations import linearize

#: Linear drag on the wing too, so that every dissipation in eq. T14 is non-zero.
LOSSY = ['load.wing_damping="0.002 N*s/m"']
FREQS = np.geomspace(5.0, 400.0, 60)
AMPS = np.array([10.0, 40.0, 75.0])


@pytest.fixture(scope="module")
def wing():
    return designs.load("flapping_wing", LOSSY)


@pytest.fixture(scope="module")
def setup(wing):
    model = linearize(wing, "derived", 75.0)
    return model, electrical_port(wing, model)


def test_the_port_and_the_state_balance(wing, setup):
    model, port = setup
    r = drive_power(wing, model, port, FREQS, AMPS)
    for name in ("load_power", "structural_loss", "dielectric_loss", "stack_loss"):
        assert np.all(getattr(r, name) > 0), name
    # ½Re(V*I) from the port against the sum of the dissipations from the state; both are
    # exact for the linear system with c_eq, so 1e-9 (the issue asks for 1e-6)
    np.testing.assert_allclose(r.real_power, r.dissipated, rtol=1e-9)


def _steady_state(wing, model, port, f: float, va: float, c_eq: float):
    """z (n,) and I by a direct dense solve with the drag as the damper c_eq on the wing."""
    m, c, k = port_matrices(model)
    w = 2 * math.pi * f
    row = load_terms(wing, model).wing
    a = (k + 1j * port.mechanical_loss_tangent * port.stack_stiffness - w**2 * m
         + 1j * w * (c + c_eq * np.outer(row, row)))
    z = np.linalg.solve(a, port.coupling * va)
    current = 1j * w * (port.complex_capacitance * va + port.coupling @ z)
    return z, current


@pytest.mark.parametrize("f", [10.0, 24.49, 48.0, 150.0])
def test_a_sampled_period_balances_with_the_true_quadratic_drag(wing, setup, f):
    model, port = setup
    va = 75.0
    r = drive_power(wing, model, port, np.array([f]), np.array([va]))
    terms = load_terms(wing, model)
    x_w = float(r.wing_amplitude[0, 0])
    c_eq = DESCRIBING_FACTOR * terms.drag * 2 * math.pi * f * x_w
    z, current = _steady_state(wing, model, port, f, va, c_eq)
    # the fixed point: the direct solve with that c_eq gives back the same wing amplitude
    assert abs(terms.wing @ z) == pytest.approx(x_w, rel=1e-12)
    # one period, sampled; the mean of a periodic integrand by the rectangle rule
    n = 4096
    w = 2 * math.pi * f
    t = np.arange(n) / (n * f)
    e = np.exp(1j * w * t)
    volts = 75.0 + va * np.cos(w * t)
    amps = (current * e).real
    vel = (1j * w * z[:, None] * e[None]).real                       # (ndof, n)
    m, c, k = port_matrices(model)
    v_w = terms.wing @ vel
    drag = terms.drag * np.abs(v_w) ** 3                            # c2|v|v·v, not c_eq
    viscous = np.einsum("it,ij,jt->t", vel, c, vel)                  # the load's dampers too
    # hysteretic and dielectric losses are defined in the frequency domain: their
    # equivalent viscous forms at ω, tan δ K_s/ω and ωC0 tan δ_e
    stack = np.einsum("it,ij,jt->t", vel, port.mechanical_loss_tangent
                      * port.stack_stiffness / w, vel)
    dielectric = w * port.blocked_capacitance * port.dielectric_loss_tangent * \
        (va * np.cos(w * t)) ** 2
    electrical = np.mean(volts * amps)        # the bias carries no mean power
    dissipated = np.mean(drag + viscous + stack + dielectric)
    # the describing function holds the drag's power exactly (mean|cos|³ = 4/3π); the
    # kink of |v|³ at v = 0 leaves a sampling error far below 1e-3
    assert electrical == pytest.approx(dissipated, rel=1e-3)
    assert electrical == pytest.approx(float(r.real_power[0, 0]), rel=1e-3)
    load = np.mean(drag + np.einsum("it,ij,jt->t", vel, terms.damping, vel))
    assert load == pytest.approx(float(r.load_power[0, 0]), rel=1e-3)


def test_a_lossless_actuator_delivers_everything_to_the_load():
    design = designs.load("flapping_wing", [*LOSSY, "damping.model=none",
                                            "stack.dielectric_loss_tangent=0",
                                            "stack.mechanical_loss_tangent=0"])
    r = analyze_power(design, FREQS, AMPS)
    np.testing.assert_allclose(r.efficiency, 1.0, rtol=1e-9)


def test_the_drag_is_amplitude_dependent_and_linear_damping_is_not(wing):
    linear = designs.load("flapping_wing", [*LOSSY, 'load.wing_drag="0 N*s^2/m^2"'])
    r = analyze_power(linear, FREQS, AMPS)
    # without the quadratic drag, powers scale with V_a² and efficiency not at all
    per_volt2 = r.real_power / AMPS[:, None] ** 2
    np.testing.assert_allclose(per_volt2, np.broadcast_to(per_volt2[-1], per_volt2.shape),
                               rtol=1e-12)
    q = analyze_power(wing, FREQS, AMPS)
    assert np.ptp(q.efficiency, axis=0).max() > 1e-3


def test_limits(wing):
    r = analyze_power(wing, FREQS, np.array([50.0, 75.0, 76.0]), 75.0)
    assert not np.any(r.within_limits[2])                # 75 V ± 76 V goes below 0 V
    flex = wing.outermost.flexure
    stress_ok = r.hinge_stress[:2] <= flex.yield_strength
    assert np.array_equal(r.within_limits[:2], stress_ok)
    # the stress is the flexure's at |φ_bias| + |φ_a|: recover |φ_a| and check the formula
    phi_bias = abs(linearize(wing, "derived", 75.0).operating_point["phi"])
    rotation = r.hinge_stress * 2 * flex.length / (flex.modulus * flex.thickness)
    assert np.all(rotation >= phi_bias - 1e-15)
    best, most = r.best_efficiency, r.largest_power
    assert best is not None and most is not None
    i = int(np.argmin(np.abs(r.amplitude_v - most.amplitude_v)))
    assert most.load_power == pytest.approx(float(np.max(r.load_power[i][r.within_limits[i]])))
    assert best.efficiency <= 1


def test_the_best_points_use_the_resonances():
    design = designs.flapping_wing()
    grid = power_map(design, (1.0, 500.0), 40, 4)
    first = analyze_power(design)
    assert first.frequency_hz[0] in grid.frequency_hz    # the first resonance is on the grid
    assert grid.amplitude_v[-1] == 75.0


def test_the_result_is_a_dataset(wing):
    ds = analyze_power(wing, FREQS, AMPS).to_dataset()
    assert ds["real_power"].dims == ("amplitude", "frequency")
    assert ds["power_density"].attrs["units"] == "W/kg"


# ---- the command ----------------------------------------------------------------------------

def test_power_json_at_the_first_resonance(cli):
    run = cli("power", "--json", "--points", "30")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)
    point = data["points"][0]
    assert point["peak_to_peak"] == 150.0 and point["amplitude"] == 75.0
    assert point["frequency_hz"] == pytest.approx(data["first_resonance_hz"], rel=1e-12)
    assert point["efficiency"] == pytest.approx(point["load_power"] / point["real_power"])
    assert data["largest_power"]["load_power"] >= point["load_power"] * (1 - 1e-12) or \
        not point["within_limits"]


def test_power_voltages_are_peak_to_peak(cli, tmp_path):
    target = tmp_path / "p.svg"
    run = cli("power", "--voltage", "150 V", "--voltage", "50 Vpp", "--frequency", "30 Hz",
              "--points", "20", "--json", "--figure", str(target))
    assert run.code == 0, run.stderr
    points = json.loads(run.stdout)["points"]
    assert [p["amplitude"] for p in points] == [75.0, 25.0]
    assert target.stat().st_size > 0
    table = cli("power", "--points", "20", "--frequency", "30 Hz")
    assert table.code == 0 and "150 V pp" in table.stdout and "best efficiency" in table.stdout


@pytest.mark.parametrize(("args", "message"), [
    (["--voltage", "200 V"], "expected within 0 V to the stack's maximum of 150 V"),
    (["--voltage", "0 V"], "expected a positive peak-to-peak voltage"),
    (["--voltage", "150"], "--voltage"),
    (["--bias", "160 V"], "--bias = 160 V"),
    (["--bias", "150 V"], "no swing fits"),
    (["--fmin", "0 Hz"], "expected 0 < --fmin < --fmax"),
    (["--points", "1"], "--points 1: expected from 2"),
    (["--frequency", "0 Hz"], "--frequency 0 Hz: expected a positive frequency"),
    (["three_layer"], "stack.capacitance: missing"),
    (["--figure", "p.txt"], "--figure"),
])
def test_power_bad_inputs(refused, args, message):
    refused(["power", *args], message)


# ---- the report section -----------------------------------------------------------------

def test_the_report_section_says_why_it_is_left_out():
    from cellact.report.builder import Context
    from cellact.report.sections import power

    section = power.build(Context(designs.three_layer()))
    assert not section.blocks and "capacitance" in section.reason


def test_the_report_section_of_the_flapping_wing():
    from cellact.report.builder import Context, Plot
    from cellact.report.sections import power

    section = power.build(Context(designs.flapping_wing()))
    assert [b.name for b in section.blocks if isinstance(b, Plot)] == ["admittance", "power"]
    assert section.summary["first_resonance"]["amplitude_V"] == 75.0
