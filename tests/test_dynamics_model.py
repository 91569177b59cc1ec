"""The fast chain model against the symbolic reference derivation (N = 1..4)."""

from __future__ import annotations

import numpy as np
import pytest

from cellact import designs
from cellact.dynamics.chain import ChainModel
from cellact.dynamics.formulations import banded_to_sparse
from cellact.dynamics.parameters import unit_parameters
from cellact.dynamics.symbolic import derive
from cellact.errors import ModelError

PARAMS = unit_parameters(designs.paper_prototype())
RTOL = 1e-10


def _configs(n: int):
    rng = np.random.default_rng(n)
    deflected = rng.normal(0, 1, 2 * n) * np.tile([0.08, 2e-4], n)
    return {"equilibrium": np.zeros(2 * n), "deflected": deflected}


def _close(a, b, floor=0.0):
    """Equal to RTOL relative to the largest entry (or to ``floor`` where b is ~0)."""
    scale = max(np.max(np.abs(b)), floor)
    assert np.max(np.abs(np.asarray(a) - b)) <= RTOL * scale, (a, b)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("config", ["equilibrium", "deflected"])
def test_fast_path_equals_symbolic(n, config):
    q = _configs(n)[config]
    sym, fast = derive(PARAMS, n), ChainModel(PARAMS, n)
    _close(fast.mass_matrix(q), sym.mass(q))
    _close(fast.stiffness(q).toarray(), sym.stiffness(q))
    _close(fast.generalized_force(q, 0.7), sym.force(q, 0.7))
    # at rest the gradient is zero: compare on the scale of K times 1 mrad
    floor = 1e-3 * np.max(np.abs(sym.stiffness(q)))
    _close(fast.potential_gradient(q), sym.gradient(q), floor)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_nonlinear_accelerations_equal_symbolic(n):
    """z̈ of the O(N) junction-coordinate dynamics, mapped to q̈, equals M⁻¹(Q - ∇V - h)."""
    rng = np.random.default_rng(10 + n)
    q = rng.normal(0, 1, 2 * n) * np.tile([0.08, 2e-4], n)
    qd = rng.normal(0, 1, 2 * n) * np.tile([20.0, 0.05], n)
    sym, fast = derive(PARAMS, n), ChainModel(PARAMS, n)
    f0 = 0.4
    qdd = np.linalg.solve(sym.mass(q), sym.force(q, f0) - sym.gradient(q) - sym.coriolis(q, qd))
    z = fast.junctions(q)
    zd = np.linalg.solve(fast.junction_map(q).toarray(), qd)
    zdd = fast.accelerations(z, zd, f0)
    phi, phid = q[0::2], qd[0::2]
    a = 2 * PARAMS.l1 * np.cos(PARAMS.theta0 + phi)
    dd = np.diff(np.concatenate(([0.0], zdd[0::2])))
    got = np.empty(2 * n)
    got[0::2] = (dd + 2 * PARAMS.l1 * np.sin(PARAMS.theta0 + phi) * phid**2) / a
    got[1::2] = zdd[1::2]
    _close(got, qdd)


@pytest.mark.parametrize("n", [1, 3])
def test_kinetic_energy_and_momenta(n):
    rng = np.random.default_rng(n)
    q = rng.normal(0, 0.05, 2 * n)
    qd = rng.normal(0, 1, 2 * n)
    fast = ChainModel(PARAMS, n)
    m = fast.mass_matrix(q)
    assert fast.kinetic_energy(q, qd) == pytest.approx(0.5 * qd @ m @ qd, rel=1e-12)
    assert np.allclose(m, m.T, rtol=0, atol=1e-14 * np.max(np.abs(m)))


@pytest.mark.parametrize("n", [1, 2, 5])
def test_junction_matrices_are_the_same_model(n):
    """M_z = Jᵀ M_q J and K_z = Jᵀ K_q J at rest, J = ∂q/∂z: banded, same physics."""
    fast = ChainModel(PARAMS, n)
    q = np.zeros(2 * n)
    jac = fast.junction_map(q).toarray()
    mz = banded_to_sparse(fast.junction_mass(q)).toarray()
    kz = banded_to_sparse(fast.junction_stiffness(q)).toarray()
    ref_m = jac.T @ fast.mass_matrix(q) @ jac
    ref_k = jac.T @ fast.stiffness(q).toarray() @ jac
    assert np.allclose(mz, ref_m, rtol=0, atol=1e-12 * np.max(np.abs(ref_m)))
    assert np.allclose(kz, ref_k, rtol=0, atol=1e-12 * np.max(np.abs(ref_k)))


def test_equilibrium_balances_the_sources():
    fast = ChainModel(PARAMS, 3)
    for f0 in (-2.0, 1.5):
        q = fast.equilibrium(f0)
        assert np.allclose(fast.potential_gradient(q), fast.generalized_force(q, f0),
                           rtol=0, atol=1e-12)
    # a pushing source meets no lever at flat, so it cannot pass it; a pulling one can
    # fold the links square
    assert fast.equilibrium(1e3)[0] > -PARAMS.theta0
    with pytest.raises(ModelError, match="past square"):
        fast.equilibrium(-1e4)


def test_round_trip_of_coordinates():
    fast = ChainModel(PARAMS, 4)
    q = np.tile([0.05, 1e-4], 4) * np.arange(1, 9) / 8
    assert np.allclose(fast.from_junctions(fast.junctions(q)), q, rtol=1e-13)
