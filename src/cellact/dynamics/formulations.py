r"""The two formulations of the linear model, chosen by name.

``derived``
    cellact's own derivation (:mod:`cellact.dynamics.chain`, checked against the
    symbolic reference :mod:`cellact.dynamics.symbolic`): any N, linearised at rest or
    about the equilibrium under a DC bias voltage; junction coordinates, banded M and K;
    convention ``energy``.
``paper``
    the printed single-unit closed form, eqs. (10)-(15), with the one repair it needs
    to have consistent units: eq. (14)'s :math:`k_x l_1 \sin^2\theta_0` becomes
    :math:`k_x l_1^2 \sin^2\theta_0`. N = 1 only, at rest; coordinates (φ_1, y_p1);
    convention ``paper`` (:math:`T^* = \dot q^T m\dot q`, right-hand side ½Ξ with
    Ξ = -f_0 l_1 sin θ0 of eq. 8); output :math:`\Delta r_4 = 2 l_1\cos\theta_0\,\varphi`
    (the DC gain factor of Sec. IV-B).

The two give the same frequencies and zeros; the paper's force input is half the
derived one (``docs/paper-errata.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import scipy.sparse as sps

from cellact.design.chain import Design
from cellact.dynamics.chain import BANDWIDTH, ChainModel
from cellact.dynamics.damping import damping_matrix
from cellact.dynamics.linear import LinearModel
from cellact.dynamics.parameters import unit_parameters
from cellact.errors import ModelError

__all__ = ["FORMULATIONS", "linearize", "chain_model", "banded_to_sparse", "sparse_to_banded"]


def chain_model(design: Design) -> ChainModel:
    """The nonlinear chain model of a design."""
    return ChainModel(unit_parameters(design), design.chain.units)


def banded_to_sparse(ab: np.ndarray) -> sps.csr_matrix:
    """Symmetric sparse matrix from upper banded storage (u + 1, n)."""
    u, n = ab.shape[0] - 1, ab.shape[1]
    diagonals, offsets = [ab[u, :]], [0]
    for k in range(1, min(u, n - 1) + 1):
        diagonals += [ab[u - k, k:], ab[u - k, k:]]
        offsets += [k, -k]
    return sps.diags(diagonals, offsets, shape=(n, n)).tocsr()


def sparse_to_banded(m: sps.spmatrix) -> np.ndarray:
    """Upper banded storage (u + 1, n) of a symmetric sparse matrix (the inverse of
    :func:`banded_to_sparse`)."""
    coo = sps.triu(m).tocoo()
    u = int(np.max(coo.col - coo.row)) if coo.nnz else 0
    ab = np.zeros((u + 1, m.shape[0]))
    ab[u + coo.row - coo.col, coo.col] = coo.data
    return ab


def derived(design: Design, bias_voltage: float = 0.0) -> LinearModel:
    """The derived formulation, linearised at the equilibrium under ``bias_voltage``."""
    params = unit_parameters(design)
    model = ChainModel(params, design.chain.units)
    f_per_v = params.drive_sign * params.force_per_volt
    q_star = model.equilibrium(f_per_v * bias_voltage)
    f_bias = f_per_v * bias_voltage
    mass = banded_to_sparse(model.junction_mass(q_star))
    stiffness = banded_to_sparse(model.junction_stiffness(q_star, f_bias))
    jac = model.junction_map(q_star)
    c_q = np.empty(model.ndof)
    c_q[0::2] = 8 * params.hinge_damping
    c_q[1::2] = 2 * params.suspension_damping
    viscous = (jac.T @ sps.diags(c_q) @ jac).tocsr()
    n = design.chain.units
    names = tuple(name for i in range(1, n + 1) for name in (f"Y_{i + 1}", f"y_p{i}"))
    top = np.zeros(model.ndof)
    top[-2] = 1.0
    phi = float(q_star[0])
    assert BANDWIDTH == 3
    return LinearModel(
        formulation="derived", convention="energy", units=n, coordinates=names,
        mass=mass, stiffness=stiffness,
        damping=damping_matrix(design.damping, mass, stiffness, viscous),
        force_input=model.junction_force(q_star), force_per_volt=f_per_v,
        output_rows={"output": top}, to_paper=jac,
        stroke_gain=2 * params.l1 * math.cos(params.theta0 + phi),
        operating_point={"bias_voltage": bias_voltage, "phi": phi},
        cell=model.junction_cell(q_star, f_bias) if model.top_mass == 0 else None,
    )


def paper(design: Design, bias_voltage: float = 0.0) -> LinearModel:
    """The printed closed form of eqs. (10)-(15) for one unit (eq. 14 repaired)."""
    if design.chain.units != 1:
        raise ModelError(f"formulation 'paper': the paper prints the single-unit closed form "
                         f"only (eqs. 10-15), and chain.units = {design.chain.units}; use "
                         "--formulation derived")
    if bias_voltage != 0:
        raise ModelError("formulation 'paper': the printed closed form is linearised at rest; "
                         "a bias voltage needs --formulation derived")
    p = unit_parameters(design)
    th, l1 = p.theta0, p.l1
    m3 = p.m1  # links 1 and 3 alike (Table I)
    m11 = l1**2 * (p.m1 / 4 + p.m2 + m3 * (5 / 4 + math.cos(2 * th))
                   + p.m4 * (1 + math.cos(2 * th))
                   + p.m_p * (1 / 4 + math.cos(2 * th) / 4)) + 2 * p.I1   # eq. (11)
    m12 = p.m_p * l1 * math.cos(th) / 2                                   # eq. (12)
    m22 = p.m_p / 2                                                        # eq. (13)
    k11 = 2 * (p.k_a + p.k_c) + p.k_x * l1**2 * math.sin(th) ** 2         # eq. (14), l1 -> l1^2
    k22 = p.k_y                                                            # eq. (15)
    mass = sps.csr_matrix(np.array([[m11, m12], [m12, m22]]))
    stiffness = sps.csr_matrix(np.diag([k11, k22]))
    viscous = sps.csr_matrix(np.diag([4 * p.hinge_damping, p.suspension_damping]))
    return LinearModel(
        formulation="paper", convention="paper", units=1, coordinates=("phi_1", "y_p1"),
        mass=mass, stiffness=stiffness,
        damping=damping_matrix(design.damping, mass, stiffness, viscous),
        force_input=np.array([0.5 * -l1 * math.sin(th), 0.0]),            # ½ Ξ, eqs. (8), (10)
        force_per_volt=p.drive_sign * p.force_per_volt,
        output_rows={"output": np.array([2 * l1 * math.cos(th), 0.0])},
        to_paper=sps.identity(2, format="csr"), stroke_gain=2 * l1 * math.cos(th),
        operating_point={"bias_voltage": 0.0, "phi": 0.0},
    )


#: Formulations by name.
FORMULATIONS: dict[str, Callable[[Design, float], LinearModel]] = {
    "derived": derived,
    "paper": paper,
}


def linearize(design: Design, formulation: str = "derived",
              bias_voltage: float = 0.0) -> LinearModel:
    """The linear model of ``design`` by the named formulation.

    Raises
    ------
    ModelError
        For an unknown formulation, or one that cannot describe the design.
    """
    if formulation not in FORMULATIONS:
        raise ModelError(f"formulation {formulation!r}: expected one of "
                         f"{', '.join(FORMULATIONS)}")
    return FORMULATIONS[formulation](design, bias_voltage)
