"""Loads on the output: the flapping wing (Sec. V-A) and the general cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sl

from cellact import designs
from cellact.analysis.frequency import frequency_response
from cellact.analysis.modes import analyze_modes
from cellact.analysis.signals import step
from cellact.analysis.simulate import energy, simulate
from cellact.design import dumps_design, loads_design
from cellact.dynamics.formulations import chain_model, linearize
from cellact.errors import ModelError


def _freqs(sets, formulation="derived", name="paper_prototype"):
    return analyze_modes(linearize(designs.load(name, sets), formulation)).natural_frequencies_hz


@pytest.mark.parametrize("formulation", ["derived", "paper"])
def test_rigid_load_equals_mass_on_link_4(formulation):
    """A rigid load of mass m is the same mass added to link 4 (one unit: link 0 is grounded)."""
    loaded = _freqs(["load.kind=mass", "load.mass=1.1 g"], formulation)
    heavier = _freqs(["layer2.output_link_mass=1.1851 g"], formulation)
    assert loaded == pytest.approx(heavier, rel=1e-10)


def test_stiff_wing_moves_with_link_4():
    """A very stiff wing spring makes the wing a rigid mass on link 4."""
    stiff = designs.load("flapping_wing", ["load.wing_stiffness=1e9 N/m"])
    rigid = designs.load("paper_prototype", ["load.kind=mass", "load.mass=1.55 g"])
    f_stiff = analyze_modes(linearize(stiff)).natural_frequencies_hz
    assert f_stiff[:2] == pytest.approx(analyze_modes(linearize(rigid)).natural_frequencies_hz,
                                        rel=1e-4)
    f = np.array([1.0, 20.0, 100.0])
    wing = frequency_response(linearize(stiff), f, output="load_1", markers=False).response
    link4 = frequency_response(linearize(stiff), f, output="output", markers=False).response
    assert wing == pytest.approx(link4, rel=1e-5)


def test_flapping_wing_adds_one_mode():
    assert len(_freqs([], name="flapping_wing")) == 3  # the 3x3 system of Sec. V-A


def test_paper_eq16_structure():
    """Eq. (16): m11' adds m_w l1^2 (1 + cos 2θ0), m13 = m_w l1 cos θ0, m33 = m_w/2, k33 = k_w."""
    d = designs.flapping_wing()
    m = linearize(d, "paper")
    mass, k = m.mass.toarray(), m.stiffness.toarray()
    th, l1, m_w = math.radians(8), 12.9e-3, 0.45e-3
    base = linearize(designs.load("paper_prototype", ["load.kind=mass", "load.mass=1.1 g"]),
                     "paper").mass.toarray()
    assert mass[0, 0] - base[0, 0] == pytest.approx(m_w * l1**2 * (1 + math.cos(2 * th)),
                                                    rel=1e-12)
    assert mass[0, 2] == pytest.approx(m_w * l1 * math.cos(th), rel=1e-12)
    assert mass[2, 2] == pytest.approx(m_w / 2, rel=1e-12)
    assert k[2, 2] == pytest.approx(11.0, rel=1e-12)


def test_printed_k33_is_a_doubled_wing_spring():
    """Erratum: with T* = q̇ᵀmq̇, eq. (16)'s k33 should be k_w/2; as printed it equals the
    derived model with twice the wing spring."""
    printed = _freqs([], "paper", "flapping_wing")
    doubled = _freqs(["load.wing_stiffness=22 N/m"], "derived", "flapping_wing")
    assert printed == pytest.approx(doubled, rel=1e-9)


def test_spring_to_ground_equilibrium_and_stiffness():
    """A spring to ground at the output: the biased equilibrium shares the force, and the
    linear K_z is the exact Hessian there (finite differences of the potential)."""
    design = designs.load("paper_prototype", ["chain.units=3", "load.kind=spring",
                                              "load.stiffness=300 N/m"])
    model = chain_model(design)
    f0 = model.p.drive_sign * model.p.force_per_volt * 60.0
    q = model.equilibrium(f0)
    z = model.junctions(q)

    def total(zz):  # potential of units, load and sources (sources: -f0 Δx)
        qq = model.from_junctions(zz)
        phi = qq[0::2]
        work = 2 * f0 * model.p.l1 * np.sum(np.cos(model.p.theta0 + phi))
        return model.potential_energy(qq) + 0.5 * zz @ (model.load_stiffness() @ zz) - work

    h = 1e-7
    grad = np.array([(total(z + h * e) - total(z - h * e)) / (2 * h) for e in np.eye(len(z))])
    assert np.max(np.abs(grad)) < 1e-6 * np.max(np.abs(model.potential_gradient(q)))
    from cellact.dynamics.formulations import banded_to_sparse

    k = banded_to_sparse(model.junction_stiffness(q, f0)).toarray()
    hess = np.array([[(total(z + h * a + h * b) - total(z + h * a - h * b)
                       - total(z - h * a + h * b) + total(z - h * a - h * b)) / (4 * h * h)
                      for b in np.eye(len(z))] for a in np.eye(len(z))])
    assert np.allclose(k, hess, rtol=1e-4, atol=1e-4 * np.max(np.abs(hess)))


def test_chain_load_and_round_trip():
    d = designs.load("paper_prototype", ["load.kind=chain", 'load.masses=["1 g", "0.5 g"]',
                                         'load.stiffnesses=["50 N/m", "20 N/m"]'])
    assert loads_design(dumps_design(d)) == d
    model = linearize(d)
    assert model.ndof == 4 and len(analyze_modes(model).natural_frequencies_hz) == 4
    m, _, k = model.dense()
    assert np.all(sl.eigvalsh(k, m) > 0)


def test_loaded_nonlinear_run_conserves_energy():
    d = designs.load("flapping_wing", ["damping.model=none"])
    model = chain_model(d)
    x0 = np.zeros(2 * model.ndof)
    x0[[0, 2]] = [2e-4, 1e-4]
    sim = simulate(d, step(0.0), 0.5, 2000, outputs=("output", "load_1"), linear=False,
                   initial_state=x0, rtol=1e-11)
    e = np.array([energy(model, x) for x in sim.states[::20]])
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-6


def test_paper_formulation_load_limits():
    with pytest.raises(ModelError, match="flapping-wing load only"):
        linearize(designs.load("paper_prototype", ["load.kind=spring",
                                                   "load.stiffness=1 N/m"]), "paper")
    with pytest.raises(ModelError, match="no such load coordinate"):
        linearize(designs.paper_prototype()).output_vector("load_1")


def test_snap_through_names_the_right_unit():
    from cellact.analysis.signals import chirp

    d = designs.load("flapping_wing", ["damping.ratio=0.002"])
    sim = simulate(d, chirp(0.3, 10.0, 60.0, 0.0, 50.0), 0.3, 2000, linear=False)
    flat = [w for w in sim.warnings if "passed flat" in w]
    assert flat and all(w.startswith("unit 1 ") for w in flat)
