"""The electrical port: Butterworth-Van Dyke, modal form, short/open circuit, conventions,
refusals and the ``cellact impedance`` command (docs/transducer.md)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import scipy.sparse as sps

from cellact import designs
from cellact.analysis.impedance import analyze_impedance, impedance
from cellact.analysis.modes import analyze_modes, natural_modes
from cellact.design.stack import PZTStack
from cellact.dynamics.electromechanics import (
    ElectricalPort,
    admittance,
    blocked_capacitance,
    electrical_port,
    open_circuit_modes,
    stack_count,
)
from cellact.dynamics.formulations import linearize
from cellact.dynamics.linear import LinearModel
from cellact.errors import DesignError

#: The built-in designs with a stack capacitance (three_layer's is set: 1 µF > k β² = 0.34 µF).
DESIGNS = [("paper_prototype", []), ("flapping_wing", []),
           ("three_layer", ['stack.capacitance="1 uF"'])]
GRID = np.geomspace(1.0, 2000.0, 400)


def one_mass(stack: PZTStack, mass: float, damping: float) -> tuple[LinearModel, ElectricalPort]:
    """A single stack driving a mass (one coordinate x): m x'' + c x' + k x = n V with
    n = k_pzt β (the blocked force per volt), and its port (eq. T1)."""
    k, n = stack.stiffness, stack.stiffness * stack.displacement_per_volt
    model = LinearModel(formulation="derived", convention="energy", units=1,
                        coordinates=("x",), mass=sps.csr_matrix([[mass]]),
                        stiffness=sps.csr_matrix([[k]]),
                        sparse_damping=sps.csr_matrix([[damping]]), force_input=np.ones(1),
                        force_per_volt=n, to_paper=sps.csr_matrix([[1.0], [0.0]]))
    assert stack.capacitance is not None
    port = ElectricalPort(stacks=1, free_capacitance=stack.capacitance,
                          blocked_capacitance=blocked_capacitance(stack),
                          coupling=np.array([n]), stack_stiffness=np.array([[k]]))
    return model, port


STACK = PZTStack(blocked_force=460.0, free_displacement=12e-6, max_voltage=150.0,
                 capacitance=0.6e-6)


def test_a_single_stack_with_a_mass_is_the_butterworth_van_dyke_circuit():
    m, c = 2e-3, 15.0
    model, port = one_mass(STACK, m, c)
    n, k = port.coupling[0], STACK.stiffness
    w = 2 * np.pi * GRID
    big_l, c_m, r = m / n**2, n**2 / k, c / n**2          # BVD motional branch
    expected = 1j * w * port.blocked_capacitance + 1 / (r + 1j * w * big_l + 1 / (1j * w * c_m))
    # both sides are the same rational function; 1e-12: a 1x1 solve in double precision
    np.testing.assert_allclose(admittance(model, port, GRID), expected, rtol=1e-12)


def test_a_single_stack_has_its_datasheet_capacitance_and_coupling():
    model, port = one_mass(STACK, 2e-3, 0.0)
    result = impedance(model, port, np.array([1e-3, 1.0]))
    # at DC the stack is free: C0 + n²/k = C_free exactly (eq. T9)
    assert result.model_free_capacitance == pytest.approx(STACK.capacitance, rel=1e-12)
    # f_p² = f_s² (1 + n²/(k C0)), so k_eff² = k β² / C_free: the material's k33² (eq. T8)
    k33_sq = STACK.stiffness * STACK.displacement_per_volt**2 / STACK.capacitance
    assert result.coupling[0] ** 2 == pytest.approx(k33_sq, rel=1e-12)


@pytest.mark.parametrize(("name", "sets"), DESIGNS)
def test_short_circuit_frequencies_are_the_modes(name, sets):
    design = designs.load(name, sets)
    result = analyze_impedance(design, GRID)
    modes = analyze_modes(linearize(design))
    # the same eigenproblem by the same function: equal to rounding
    np.testing.assert_allclose(result.resonances_hz, modes.natural_frequencies_hz, rtol=1e-12)
    # a rank-one stiffening raises every frequency, by no more than to the next (interlacing)
    assert np.all(result.antiresonances_hz >= result.resonances_hz * (1 - 1e-12))
    assert np.all(result.antiresonances_hz[:-1] <= result.resonances_hz[1:] * (1 + 1e-12))


@pytest.mark.parametrize(("name", "sets"), DESIGNS)
def test_the_admittance_is_its_modal_sum(name, sets):
    design = designs.load(name, sets)
    model = linearize(design)
    port = electrical_port(design, model).lossless()
    modal = model.modal_damping
    # the modal sum below is exact for a complete modal term and no sparse damping
    assert modal is not None and modal.complete
    assert not np.any(model.sparse_damping.toarray())
    w2, phi = natural_modes(model)
    w = 2 * np.pi * GRID[:, None]
    weight = (port.coupling @ phi) ** 2
    expected = 1j * w[:, 0] * port.blocked_capacitance + (
        1j * w * weight / (w2 - w**2 + 2j * modal.ratio * np.sqrt(w2) * w)).sum(axis=1)
    # dense solve against modal superposition: 1e-8 covers the conditioning of K - ω²M
    np.testing.assert_allclose(admittance(model, port, GRID), expected, rtol=1e-8)


@pytest.mark.parametrize(("name", "sets"), DESIGNS)
def test_the_admittance_vanishes_at_the_open_circuit_frequencies(name, sets):
    design = designs.load(name, [*sets, "damping.model=none"])
    model = linearize(design)
    port = electrical_port(design, model).lossless()
    w2, _ = open_circuit_modes(model, port)
    f_p = np.sqrt(w2) / (2 * math.pi)
    y = admittance(model, port, f_p)
    # Q = 0 there: |Y| against the blocked capacitance's ωC0, to 1e-6 (eigenvalue rounding
    # is amplified by the pole next to each zero)
    assert np.all(np.abs(y) / (2 * np.pi * f_p * port.blocked_capacitance) < 1e-6)


def test_the_paper_convention_gives_the_same_admittance():
    design = designs.load("flapping_wing", ["damping.model=none"])
    energy = linearize(design)
    # the same physics written with M, K, C and b halved: T* = q̇ᵀ M q̇ (eq. T3)
    half = dataclasses.replace(energy, convention="paper", mass=energy.mass * 0.5,
                               stiffness=energy.stiffness * 0.5,
                               sparse_damping=energy.sparse_damping * 0.5,
                               force_per_volt=energy.force_per_volt * 0.5, cell=None)
    port_e, port_p = electrical_port(design, energy), electrical_port(design, half)
    np.testing.assert_allclose(port_p.coupling, port_e.coupling, rtol=1e-15)
    np.testing.assert_allclose(admittance(half, port_p, GRID), admittance(energy, port_e, GRID),
                               rtol=1e-10)


def test_the_stacks_are_counted_through_the_layers():
    assert stack_count(designs.paper_prototype()) == 6        # 6 lumped units, 1 stack each
    assert stack_count(designs.three_layer()) == 12           # 1 x 4 x 3


def test_losses_make_the_port_take_real_power():
    design = designs.load("flapping_wing", ["damping.model=none"])
    result = analyze_impedance(design, GRID)
    # Re Y ≥ 0 everywhere for a passive port; the dielectric loss alone gives ωC0 tan δ_e
    assert np.all(result.admittance.real > 0)
    low = result.admittance[0].real / (2 * np.pi * GRID[0] * result.blocked_capacitance)
    assert low == pytest.approx(design.stack.dielectric_loss_tangent, rel=0.2)


@pytest.mark.parametrize(("sets", "message"), [
    ([], "stack.capacitance: missing"),
    (['stack.capacitance="0.3 uF"'], "expected more than k_pzt β²"),
])
def test_a_stack_without_a_usable_capacitance_is_refused(sets, message):
    design = designs.load("three_layer", sets)
    with pytest.raises(DesignError, match=message):
        analyze_impedance(design, GRID)


def test_the_result_is_a_dataset():
    ds = analyze_impedance(designs.flapping_wing(), GRID).to_dataset()
    assert ds["admittance_magnitude"].attrs["units"] == "S" and ds.sizes["mode"] == 3


# ---- the command ----------------------------------------------------------------------------

def test_impedance_json_is_si(cli):
    run = cli("impedance", "flapping_wing", "--json", "--points", "50")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)
    assert len(data["frequency_hz"]) == 50 and data["stacks"] == 6
    assert data["blocked_capacitance"] == pytest.approx(6 * (0.6e-6 - 460 * 12e-6 / 150**2))
    assert [m["mode"] for m in data["modes"]] == [1, 2, 3]


def test_impedance_csv_and_figure(cli, tmp_path):
    target = tmp_path / "y.png"
    run = cli("impedance", "--csv", "--points", "20", "--figure", str(target))
    assert run.code == 0, run.stderr
    assert run.stdout.splitlines()[0] == "frequency_hz,magnitude_S,phase_deg,real_S,imag_S"
    assert len(run.stdout.splitlines()) == 21 and target.stat().st_size > 0
    again = cli("impedance", "--points", "20", "--figure", str(target))
    assert again.code == 2 and "exists" in again.stderr


@pytest.mark.parametrize(("args", "message"), [
    (["--fmin", "0 Hz"], "expected 0 < --fmin < --fmax"),
    (["--fmin", "10 Hz", "--fmax", "5 Hz"], "expected 0 < --fmin < --fmax"),
    (["--fmax", "2 GHz"], "expected at most 1 GHz"),
    (["--points", "1"], "--points 1: expected from 2"),
    (["--fmin", "3"], "--fmin"),
    (["--csv", "--json"], "expected one of them"),
    (["--bias", "200 V"], "--bias = 200 V"),
    (["three_layer"], "stack.capacitance: missing"),
    (["--set", 'stack.capacitance="0.1 uF"'], "expected more than k_pzt β²"),
    (["--figure", "y.txt"], "--figure"),
])
def test_impedance_bad_inputs(refused, args, message):
    refused(["impedance", *args], message)
