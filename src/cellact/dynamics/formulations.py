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
derived one (``docs/paper-errata.md``). Both carry their damping as a sparse part and a
modal term (:func:`cellact.dynamics.damping.damping_terms`), so that linearising a long
chain forms no dense matrix.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import scipy.sparse as sps

from cellact.design.chain import Design
from cellact.design.load import FlappingWingLoad, MassLoad
from cellact.dynamics.chain import BANDWIDTH, ChainModel
from cellact.dynamics.damping import damping_terms
from cellact.dynamics.linear import LinearModel
from cellact.dynamics.parameters import unit_parameters
from cellact.errors import ModelError

__all__ = ["FORMULATIONS", "linearize", "chain_model", "banded_to_sparse", "sparse_to_banded"]


def chain_model(design: Design) -> ChainModel:
    """The nonlinear chain model of a design, with its load."""
    load = None if design.load is None else design.load.network()
    return ChainModel(unit_parameters(design), design.chain.units, load)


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
    model = chain_model(design)
    params = model.p
    f_per_v = params.drive_sign * params.force_per_volt
    q_star = model.equilibrium(f_per_v * bias_voltage)
    f_bias = f_per_v * bias_voltage
    mass = banded_to_sparse(model.junction_mass(q_star))
    stiffness = banded_to_sparse(model.junction_stiffness(q_star, f_bias))
    jac = model.junction_map(q_star)
    c_q = np.empty(model.nq)
    c_q[0::2] = 8 * params.hinge_damping
    c_q[1::2] = 2 * params.suspension_damping
    viscous = (jac.T @ sps.diags(c_q) @ jac).tocsr()
    n = design.chain.units
    names = tuple(name for i in range(1, n + 1) for name in (f"Y_{i + 1}", f"y_p{i}"))
    names += tuple(f"load_{j + 1}" for j in range(model.extra))
    outputs = {"output": np.eye(1, model.ndof, 2 * n - 2).ravel()}
    if model.load is not None:
        outputs["load"] = model.load.lever * outputs["output"]
        for j in range(model.extra):
            outputs[f"load_{j + 1}"] = np.eye(1, model.ndof, 2 * n + j).ravel()
    phi = float(q_star[0])
    assert BANDWIDTH == 3
    c_sparse, modal = damping_terms(design.damping, mass, stiffness, viscous)
    return LinearModel(
        formulation="derived", convention="energy", units=n, coordinates=names,
        mass=mass, stiffness=stiffness,
        sparse_damping=(c_sparse + model.load_damping()).tocsr(), modal_damping=modal,
        force_input=model.junction_force(q_star), force_per_volt=f_per_v,
        output_rows=outputs, to_paper=jac,
        stroke_gain=2 * params.l1 * math.cos(params.theta0 + phi),
        operating_point={"bias_voltage": bias_voltage, "phi": phi},
        cell=model.junction_cell(q_star, f_bias) if model.load is None else None,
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
    load = design.load
    m_c, m_w, k_w, b_w = 0.0, 0.0, 0.0, 0.0
    if isinstance(load, FlappingWingLoad):
        m_c, m_w, k_w, b_w = (load.coupling_mass, load.wing_mass, load.wing_stiffness,
                              load.wing_damping)
    elif isinstance(load, MassLoad):
        m_c = load.mass
    elif load is not None:
        raise ModelError(f"formulation 'paper': the paper models the flapping-wing load only "
                         f"(eq. 16); a {load.kind!r} load needs --formulation derived")
    if load is not None and load.lever != 1:
        raise ModelError("formulation 'paper': eq. (16) has no lever; use --formulation derived")
    m3 = p.m1  # links 1 and 3 alike (Table I)
    m4 = p.m4 + m_c  # eq. (16): m4' = m4 + mc
    c2 = math.cos(2 * th)
    m11 = (l1**2 * (p.m1 / 4 + p.m2 + m3 * (5 / 4 + c2) + m4 * (1 + c2)
                    + p.m_p * (1 / 4 + c2 / 4)) + 2 * p.I1              # eq. (11)
           + m_w * l1**2 * (1 + c2))                                     # eq. (16)
    m12 = p.m_p * l1 * math.cos(th) / 2                                   # eq. (12)
    m22 = p.m_p / 2                                                        # eq. (13)
    k11 = 2 * (p.k_a + p.k_c) + p.k_x * l1**2 * math.sin(th) ** 2         # eq. (14), l1 -> l1^2
    k22 = p.k_y                                                            # eq. (15)
    out = 2 * l1 * math.cos(th)
    if m_w > 0:  # eq. (16): m13 = m_w l1 cos θ0, m33 = ½ m_w, k33 = k_w, y_w relative to link 4
        m13 = m_w * l1 * math.cos(th)
        mass_arr = np.array([[m11, m12, m13], [m12, m22, 0.0], [m13, 0.0, m_w / 2]])
        k_arr = np.diag([k11, k22, k_w])
        c_extra = np.diag([0.0, 0.0, b_w / 2])
        names: tuple[str, ...] = ("phi_1", "y_p1", "y_w")
        outputs = {"output": np.array([out, 0.0, 0.0]), "load": np.array([out, 0.0, 0.0]),
                   "load_1": np.array([out, 0.0, 1.0])}
    else:
        mass_arr = np.array([[m11, m12], [m12, m22]])
        k_arr = np.diag([k11, k22])
        c_extra = np.zeros((2, 2))
        names = ("phi_1", "y_p1")
        outputs = {"output": np.array([out, 0.0])}
        if load is not None:
            outputs["load"] = outputs["output"]
    n = len(names)
    mass = sps.csr_matrix(mass_arr)
    stiffness = sps.csr_matrix(k_arr)
    viscous = np.zeros((n, n))
    viscous[0, 0], viscous[1, 1] = 4 * p.hinge_damping, p.suspension_damping
    force = np.zeros(n)
    force[0] = 0.5 * -l1 * math.sin(th)                                   # ½ Ξ, eqs. (8), (10)
    c_sparse, modal = damping_terms(design.damping, mass, stiffness, sps.csr_matrix(viscous))
    return LinearModel(
        formulation="paper", convention="paper", units=1, coordinates=names,
        mass=mass, stiffness=stiffness,
        sparse_damping=(c_sparse + sps.csr_matrix(c_extra)).tocsr(), modal_damping=modal,
        force_input=force, force_per_volt=p.drive_sign * p.force_per_volt,
        output_rows=outputs, to_paper=sps.eye(2, n, format="csr"), stroke_gain=out,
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
