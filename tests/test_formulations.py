"""The derived and the printed formulation; linearisation, damping, state space."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.linalg as sl

from cellact import designs
from cellact.analysis.modes import analyze_modes
from cellact.dynamics.chain import ChainModel
from cellact.dynamics.formulations import linearize
from cellact.dynamics.parameters import derived_force_per_volt, unit_parameters
from cellact.errors import ModelError


@pytest.fixture(scope="module")
def both(prototype):
    return linearize(prototype, "derived"), linearize(prototype, "paper")


def test_printed_matrices_are_half_the_energy_ones(both, prototype):
    """Eq. (10)'s m, k are half of M, K with T = ½ q̇ᵀ M q̇ (the convention factor), once
    eq. (14) has its l1²; the paper is right there."""
    derived, paper = both
    chain = ChainModel(unit_parameters(prototype), 1)
    m_q = chain.mass_matrix(np.zeros(2))
    k_q = chain.stiffness(np.zeros(2)).toarray()
    assert np.allclose(m_q, 2 * paper.mass.toarray(), rtol=1e-12)
    assert np.allclose(k_q, 2 * paper.stiffness.toarray(), rtol=1e-12)
    assert derived.convention == "energy" and paper.convention == "paper"


def test_same_frequencies_and_zero(both):
    derived, paper = both
    md, mp = analyze_modes(derived), analyze_modes(paper)
    assert md.natural_frequencies_hz == pytest.approx(mp.natural_frequencies_hz, rel=1e-10)
    assert md.zeros_hz == pytest.approx(mp.zeros_hz, rel=1e-10)


def test_prototype_frequencies_hand_worked(both):
    # hand-worked from Table I with eq. (14) repaired: det(K - w^2 M) = 0 with
    # m11 = 1.27195e-6, m12 = 7.6647e-5, m22 = 6e-3, k11 = 0.091015, k22 = 4300
    r = analyze_modes(both[1])
    assert r.natural_frequencies_hz == pytest.approx([40.994, 291.62], rel=2e-4)


def test_zero_equals_sqrt_k22_over_m22(both, prototype):
    """Sec. IV-C: the complex zero of ΔR4/F0 is at sqrt(k22/m22)."""
    for model in both:
        m, k = model.mass.toarray(), model.stiffness.toarray()
        if model.formulation == "derived":  # z = (Y_2, y_p1): compare in q via J
            jac = model.to_paper.toarray()
            jinv = np.linalg.inv(jac)
            m, k = jinv.T @ m @ jinv, jinv.T @ k @ jinv
        expected = math.sqrt(k[1, 1] / m[1, 1]) / (2 * math.pi)
        assert analyze_modes(model).zeros_hz == pytest.approx([expected], rel=1e-10)
    assert expected == pytest.approx(134.7, abs=0.05)  # the paper's 134.7 Hz


def test_paper_force_is_half_the_derived(both):
    """Erratum: eqs. (8) and (10) give the force input half of a source at both corners."""
    derived, paper = both
    g_d = control.dcgain(derived.to_control())
    g_p = control.dcgain(paper.to_control())
    assert g_d == pytest.approx(2 * g_p, rel=1e-10)


@pytest.mark.parametrize("n", [1, 2, 3, 7])
def test_two_n_modes_for_n_units(n):
    model = linearize(designs.load("paper_prototype", [f"chain.units={n}"]))
    r = analyze_modes(model)
    assert len(r.natural_frequencies_hz) == 2 * n
    assert np.all(np.diff(r.natural_frequencies_hz) > 0)


def test_paper_formulation_limits():
    with pytest.raises(ModelError, match="single-unit closed form only"):
        linearize(designs.muscle_chain(), "paper")
    with pytest.raises(ModelError, match="linearised at rest"):
        linearize(designs.paper_prototype(), "paper", bias_voltage=50.0)
    with pytest.raises(ModelError, match="formulation 'exact': expected one of derived, paper"):
        linearize(designs.paper_prototype(), "exact")


def test_bias_stiffens_and_moves_the_operating_point(prototype):
    rest, biased = linearize(prototype), linearize(prototype, bias_voltage=50.0)
    assert biased.operating_point["phi"] > 0  # contracting units open the rhombus
    f_rest = analyze_modes(rest).natural_frequencies_hz
    f_bias = analyze_modes(biased).natural_frequencies_hz
    assert f_bias[0] > f_rest[0]


def test_state_space_exports_agree(prototype):
    model = linearize(prototype)
    sys_c = model.to_control()
    sys_s = model.to_scipy()
    w = 2 * math.pi * 10.0
    h_c = complex(sys_c(1j * w))
    ss = model.state_space()
    h_direct = (ss.C @ np.linalg.solve(1j * w * np.eye(4) - ss.A, ss.B))[0, 0]
    assert h_c == pytest.approx(h_direct, rel=1e-9)
    assert np.allclose(sys_s.A, ss.A) and np.allclose(sys_s.B, ss.B) and np.allclose(sys_s.C,
                                                                                      ss.C)
    # static gain equals the static solve K z = b V
    m, c, k = model.dense()
    static = model.output_vector("output") @ np.linalg.solve(k, model.input_vector("voltage"))
    assert control.dcgain(sys_c) == pytest.approx(static, rel=1e-10)


@pytest.mark.parametrize(
    ("sets", "check"),
    [
        (["damping.model=modal", "damping.ratio=0.03"], "modal"),
        (["damping.model=rayleigh", "damping.alpha=2 1/s", "damping.beta=1e-5 s"], "rayleigh"),
        (["damping.model=none"], "none"),
    ],
)
def test_damping_models(sets, check):
    model = linearize(designs.load("paper_prototype", sets))
    ss = model.state_space()
    poles = sl.eigvals(ss.A)
    wn = np.abs(poles)
    zeta = -poles.real / wn
    if check == "modal":
        assert zeta == pytest.approx(np.full(4, 0.03), rel=1e-8)
    elif check == "rayleigh":
        assert zeta == pytest.approx(0.5 * (2 / wn + 1e-5 * wn), rel=1e-8)
    else:
        assert np.max(np.abs(zeta)) < 1e-10


def test_viscous_hinge_damping_dissipates():
    model = linearize(designs.load("paper_prototype", [
        "damping.model=viscous", "damping.hinge=0.05 N*mm*s/rad",
        "damping.suspension=0.2 N*s/m"]))
    poles = sl.eigvals(model.state_space().A)
    assert np.all(poles.real < 0)


def test_derived_force_per_volt():
    # f0/V = k_x * delta_in / (2 V_max): 12 N/mm * 480 um / (2 * 150 V) = 0.0192 N/V
    design = designs.load("paper_prototype")
    assert derived_force_per_volt(design) == pytest.approx(0.0192, rel=1e-10)
    assert design.drive.force_per_volt == pytest.approx(0.062)


def test_lumped_outermost_has_no_dynamics():
    design = designs.paper_prototype()
    import dataclasses

    lumped = dataclasses.replace(design, layers=design.layers[:1])
    with pytest.raises(ModelError, match="needs a rhombus as the outermost layer"):
        linearize(lumped)
