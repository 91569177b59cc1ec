"""Statics: exact kinematics, the stiffness network, the layered performance."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.optimize import minimize

from cellact import designs
from cellact.statics.kinematics import (
    flat_input_displacement,
    link_angle,
    output_displacement,
    small_angle_output,
    square_input_displacement,
)
from cellact.statics.network import (
    Source,
    free_output,
    hinge_rotation_stiffness,
    linear_output,
    link_axial_stiffness,
)
from cellact.statics.performance import analyze_statics, stroke_curve

DEG8 = math.radians(8)
L1 = 12.9e-3


def test_exact_kinematics_prototype_hand_worked():
    # cos(theta) = cos 8 deg - 480 um / (2 * 12.9 mm) = 0.990268069 - 0.018604651 = 0.971663418
    # sin(theta) = 0.236368786; dy = 2 * 12.9 mm * (0.236368786 - 0.139173101) = 2.50765 mm
    assert output_displacement(DEG8, L1, -480e-6) == pytest.approx(2.50764867097e-3, rel=1e-10)
    assert math.degrees(link_angle(DEG8, L1, -480e-6)) == pytest.approx(13.6723217542, rel=1e-10)
    # small angle: 480 um * cot 8 deg = 3.41538 mm
    assert small_angle_output(DEG8, -480e-6) == pytest.approx(3.41537746674e-3, rel=1e-10)


def test_flat_and_square_limits():
    # flat: 2 * 12.9 mm * (1 - cos 8 deg) = 251.084 um; square: -2 * 12.9 mm * cos 8 deg
    assert flat_input_displacement(DEG8, L1) == pytest.approx(251.083826467e-6, rel=1e-10)
    assert square_input_displacement(DEG8, L1) == pytest.approx(-25.5489161735e-3, rel=1e-10)
    assert output_displacement(DEG8, L1, flat_input_displacement(DEG8, L1)) == pytest.approx(
        -2 * L1 * math.sin(DEG8), rel=1e-12)
    assert np.isnan(output_displacement(DEG8, L1, 260e-6))


def test_small_stroke_matches_small_angle_gain():
    x = np.array([-1e-9, 1e-9])
    assert output_displacement(DEG8, L1, x) == pytest.approx(small_angle_output(DEG8, x),
                                                             rel=1e-6)


def test_linear_network_independent_sympy_derivation(prototype):
    """Thevenin output of the rhombus, derived with SymPy from the energy in (phi, e, dy)."""
    layer = prototype.layers[1]
    k_in, delta = 150e3, -480e-6
    phi, e = sp.symbols("phi e")
    s, c, l1 = sp.sin(layer.theta0), sp.cos(layer.theta0), layer.oblique_link_length
    kh, kax = hinge_rotation_stiffness(layer), link_axial_stiffness(layer)
    dx = -2 * l1 * s * phi + 2 * c * e
    dy = 2 * l1 * c * phi + 2 * s * e
    energy = kh * phi**2 / 2 + 2 * kax * e**2 + k_in * (dx - delta) ** 2 / 2
    free = sp.solve([sp.diff(energy, phi), sp.diff(energy, e)], [phi, e])
    free_dy = float(dy.subs(free))
    # stiffness: hold dy = y, no source; energy = k_out y^2 / 2 at the optimum
    y, lam = sp.symbols("y lam")
    held = kh * phi**2 / 2 + 2 * kax * e**2 + k_in * dx**2 / 2 - lam * (dy - y)
    sol = sp.solve([sp.diff(held, v) for v in (phi, e, lam)], [phi, e, lam])
    k_out = float(sol[lam] / y)
    result = linear_output(layer, Source(delta, k_in))
    assert result.free_displacement == pytest.approx(free_dy, rel=1e-10)
    assert result.stiffness == pytest.approx(k_out, rel=1e-10)


def test_large_stroke_solver_against_direct_minimisation(prototype):
    """free_output (1-D bracketing) equals a plain 2-D minimisation of the same energy."""
    layer = prototype.layers[1]
    k_in, delta = 143.75e3, -480e-6
    l1, th0 = layer.oblique_link_length, layer.theta0
    kh, kax = hinge_rotation_stiffness(layer), link_axial_stiffness(layer)

    def energy(v):
        phi, e_um = v
        e = e_um * 1e-6
        dx = 2 * ((l1 + e) * math.cos(th0 + phi) - l1 * math.cos(th0))
        return (kh * phi**2 / 2 + 2 * kax * e**2 + k_in * (dx - delta) ** 2 / 2) * 1e3

    best = minimize(energy, [0.05, 0.0], method="Nelder-Mead",
                    options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 20000})
    got = free_output(layer, Source(delta, k_in))
    assert got.rotation == pytest.approx(best.x[0], rel=1e-6)
    assert energy([got.rotation, got.elongation * 1e6]) <= best.fun * (1 + 1e-9)


@pytest.mark.parametrize("delta", [-1e-9, 1e-9])
def test_large_stroke_tends_to_linear(prototype, delta):
    layer = prototype.layers[1]
    inner = Source(delta, 143.75e3)
    assert free_output(layer, inner).output == pytest.approx(
        linear_output(layer, inner).free_displacement, rel=1e-6)


def test_prototype_statics(prototype):
    r = analyze_statics(prototype)
    fd = r.free_displacement
    assert fd.ideal == pytest.approx(3.41537746674e-3, rel=1e-10)  # hand-worked above
    assert fd.kinematic == pytest.approx(2.50764867097e-3, rel=1e-10)  # hand-worked above
    # compliance only takes away: compliant < kinematic, linearised < ideal
    assert fd.compliant < fd.kinematic and fd.compliant_linear < fd.ideal
    assert fd.compliant == pytest.approx(fd.kinematic, rel=0.05)
    assert r.output_motion == "extends"  # the APAs contract, so the rhombus opens
    assert r.length == pytest.approx(13e-3)
    assert r.effective_strain == pytest.approx(fd.compliant / 13e-3, rel=1e-12)
    assert r.layers[1].input.kinematic == pytest.approx(-480e-6, rel=1e-12)
    # no statics warning; the two of Table I's k_x and the paper's f0 (tests/test_lumped_elements)
    assert [w.split(" = ")[0] for w in r.warnings] == ["layer2.k_x", "drive.force_per_volt"]


def test_blocked_force_rigid_link_limit(prototype):
    """With links far stiffer than the units inside, F_out = k_in delta tan(theta0)."""
    stiff = dataclasses.replace(prototype.layers[1].flexure, thickness=2e-3, length=2.5e-3)
    layer = dataclasses.replace(prototype.layers[1], flexure=stiff)
    k_in, delta = 1e3, -480e-6
    out = linear_output(layer, Source(delta, k_in))
    assert abs(out.blocked_force) == pytest.approx(k_in * abs(delta) * math.tan(DEG8), rel=0.02)


def test_chain_scales_stroke_and_stiffness(prototype):
    one = analyze_statics(prototype)
    five = analyze_statics(designs.muscle_chain())
    assert five.free_displacement.compliant == pytest.approx(5 * one.free_displacement.compliant,
                                                             rel=1e-12)
    assert five.stiffness == pytest.approx(one.stiffness / 5, rel=1e-12)
    assert five.blocked_force == pytest.approx(one.blocked_force, rel=1e-12)
    assert five.effective_strain == pytest.approx(one.effective_strain, rel=1e-12)
    assert five.mass == pytest.approx(5 * one.mass, rel=1e-12)


def test_energy_density_definitions(prototype):
    r = analyze_statics(prototype)
    layer = prototype.layers[1]
    assert r.work_per_stroke == pytest.approx(0.5 * r.blocked_force * r.free_displacement.compliant)
    assert r.energy_density == pytest.approx(
        r.work_per_stroke / (13e-3 * 28e-3 * layer.flexure.width), rel=1e-12)
    assert r.specific_energy == pytest.approx(r.work_per_stroke / r.mass, rel=1e-12)


def test_stroke_is_linear_at_low_voltage(prototype):
    # the shallow rhombus is already 0.25 % non-linear at 2 V; at 10-20 mV it is linear
    curve = stroke_curve(prototype, [0.0, 0.01, 0.02])
    assert curve["compliant"][0] == 0.0
    assert curve["compliant"][2] == pytest.approx(2 * curve["compliant"][1], rel=1e-4)


def test_warning_rhombus_goes_flat():
    design = designs.load("paper_prototype", ["layer1.output_motion=extends"])
    r = analyze_statics(design)
    assert any("goes flat at an input of 251.1 µm" in w for w in r.warnings)
    assert r.free_displacement.kinematic == pytest.approx(2 * L1 * math.sin(DEG8), rel=1e-12)


def test_warning_flexure_over_yield():
    design = designs.load("paper_prototype", ["layer2.flexure.yield_strength=100 MPa"])
    warnings = [w for w in analyze_statics(design).warnings if w.startswith("layer2: ")]
    assert len(warnings) == 1 and "over their yield strength of 100 MPa" in warnings[0]


def test_warning_units_do_not_fit(three_layer):
    design = designs.load("three_layer", ["layer2.body_width=10 mm"])
    assert any("4 units of 3 mm in series are longer than body_width" in w
               for w in analyze_statics(design).warnings)


def test_cli_statics_json(cli):
    run = cli("statics", "--json")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)
    assert set(data["free_displacement"]) >= {"ideal", "kinematic", "compliant"}
    assert data["free_displacement"]["kinematic"] == pytest.approx(2.50764867097e-3, rel=1e-10)
    for key in ("blocked_force", "stiffness", "effective_strain", "length"):
        assert isinstance(data[key], float)
    assert [layer["gain"] for layer in data["layers"]] == pytest.approx(
        [80 / 12, 28 / 13 / math.tan(DEG8)], rel=1e-12)


def test_cli_validate_json_is_si(cli):
    run = cli("validate", "--json", "--set", "layer2.theta0=6 deg")
    data = json.loads(run.stdout)
    assert data["units"] == "SI"
    assert data["layers"][1]["theta0"] == pytest.approx(math.radians(6), rel=1e-15)
    assert data["layers"][1]["flexure"]["thickness"] == pytest.approx(1e-4, rel=1e-15)


def test_cli_validate_table_and_warning(cli):
    run = cli("validate", "--set", "layer1.output_motion=extends")
    assert run.code == 0
    assert "8 deg" in run.stdout and "12 N/mm" in run.stdout
    assert run.stderr.startswith("warning: layer2: the rhombus goes flat")


def test_cli_builtin_name(cli):
    run = cli("statics", "three_layer", "--json")
    assert run.code == 0 and len(json.loads(run.stdout)["layers"]) == 3
