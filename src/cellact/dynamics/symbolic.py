r"""The reference derivation: Lagrangian of a chain of N units from the link positions (SymPy).

This is independent of :mod:`cellact.dynamics.chain`: it writes the position of every
link's centre of mass in the plane, differentiates to velocities, and forms

.. math::
    T = \sum_{i}\Big[\sum_{\text{both sides}}\sum_{j=1}^{3}\tfrac12 m_j |v_{Cij}|^2
        + \tfrac12 m_4 |v_{Ci0}|^2 + \tfrac12 m_4 |v_{Ci4}|^2
        + 4\cdot\tfrac12 I_1\dot\varphi_i^2 + \tfrac12 m_p |v_{pi}|^2\Big],

with the suspended mass at the height of the side links' centre plus :math:`y_{pi}`;

.. math::
    V = \sum_i \Big[4\cdot\tfrac12 k_a\varphi_i^2 + 4\cdot\tfrac12 k_c\varphi_i^2
        + 2\cdot\tfrac12 k_x\big(l_1\cos\theta_i - l_1\cos\theta_0\big)^2
        + 2\cdot\tfrac12 k_y y_{pi}^2\Big],

eight hinges, and a k_x and a k_y at each end of the suspended mass (Fig. 4b); and the
generalized force of a source f0 at each corner from its virtual work,
:math:`\delta W = 2 f_0\,\delta(l_1\cos\theta_i)`.

It is slow (symbolic), meant for N of 1 to 4: the tests hold the fast path to it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from cellact.dynamics.parameters import UnitParameters

__all__ = ["SymbolicChain", "derive"]


@dataclass(frozen=True)
class SymbolicChain:
    """Numeric functions of the symbolic model, q ordered [φ_1, y_p1, ..., φ_N, y_pN].

    Attributes
    ----------
    kinetic : sympy.Expr
        T(q, q̇) in symbols.
    potential : sympy.Expr
        V(q).
    mass, stiffness, gradient, force, coriolis : callable
        M(q); ∂²V/∂q²; ∂V/∂q; Q(q, f0); h(q, q̇) = Ṁ q̇ - ∂T/∂q.
    """

    kinetic: sp.Expr
    potential: sp.Expr
    mass: Callable[[np.ndarray], np.ndarray]
    stiffness: Callable[[np.ndarray], np.ndarray]
    gradient: Callable[[np.ndarray], np.ndarray]
    force: Callable[[np.ndarray, float], np.ndarray]
    coriolis: Callable[[np.ndarray, np.ndarray], np.ndarray]


def derive(params: UnitParameters, units: int) -> SymbolicChain:
    """Derive the chain's Lagrangian symbolically and return numeric functions of it."""
    return _derive(params, units)


@cache
def _derive(params: UnitParameters, units: int) -> SymbolicChain:
    p = params
    th0, l1 = sp.Float(p.theta0, 30), sp.Float(p.l1, 30)
    phis = sp.symbols(f"phi1:{units + 1}")
    ys = sp.symbols(f"y1:{units + 1}")
    dphis = sp.symbols(f"dphi1:{units + 1}")
    dys = sp.symbols(f"dy1:{units + 1}")
    f0 = sp.Symbol("f0")
    q = [v for pair in zip(phis, ys, strict=True) for v in pair]
    qd = [v for pair in zip(dphis, dys, strict=True) for v in pair]
    l2 = sp.Float(3e-3)  # side-link length and apex offsets: constants, they drop out
    xa = sp.Float(2e-3)

    def velocity(point: sp.Matrix) -> sp.Matrix:
        return sp.Matrix([sum(sp.diff(comp, v) * dv for v, dv in zip(q, qd, strict=True))
                          for comp in point])

    kinetic = sp.Integer(0)
    potential = sp.Integer(0)
    base = sp.Integer(0)
    for i in range(units):
        th = th0 + phis[i]
        c, s = sp.cos(th), sp.sin(th)
        points = {
            "link0": sp.Matrix([xa / 2, base]),
            "link1": sp.Matrix([xa + l1 * c / 2, base + l1 * s / 2]),
            "link2": sp.Matrix([xa + l1 * c, base + l1 * s + l2 / 2]),
            "link3": sp.Matrix([xa + l1 * c / 2, base + 3 * l1 * s / 2 + l2]),
            "link4": sp.Matrix([xa / 2, base + 2 * l1 * s + l2]),
            "mass": sp.Matrix([0, base + l1 * s + l2 / 2 + ys[i]]),
        }
        v = {k: velocity(pt) for k, pt in points.items()}
        sq = {k: (vec.T * vec)[0] for k, vec in v.items()}
        kinetic += (2 * sp.Rational(1, 2) * (p.m1 * sq["link1"] + p.m2 * sq["link2"]
                                             + p.m1 * sq["link3"])
                    + sp.Rational(1, 2) * p.m4 * (sq["link0"] + sq["link4"])
                    + 4 * sp.Rational(1, 2) * p.I1 * dphis[i] ** 2
                    + sp.Rational(1, 2) * p.m_p * sq["mass"])
        potential += (4 * sp.Rational(1, 2) * (p.k_a + p.k_c) * phis[i] ** 2
                      + 2 * sp.Rational(1, 2) * p.k_x * (l1 * c - l1 * sp.cos(th0)) ** 2
                      + 2 * sp.Rational(1, 2) * p.k_y * ys[i] ** 2)
        base = base + 2 * l1 * s
    work = sum(2 * f0 * l1 * sp.cos(th0 + phis[i]) for i in range(units))
    force = sp.Matrix([sp.diff(work, v) for v in q])
    mass = sp.hessian(kinetic, qd)
    grad = sp.Matrix([sp.diff(potential, v) for v in q])
    hess = sp.hessian(potential, q)
    momenta = mass * sp.Matrix(qd)
    mdot_qd = sp.Matrix([sum(sp.diff(mom, v) * dv for v, dv in zip(q, qd, strict=True))
                         for mom in momenta])
    coriolis = mdot_qd - sp.Matrix([sp.diff(kinetic, v) for v in q])

    f_mass = sp.lambdify([q], mass, "numpy")
    f_hess = sp.lambdify([q], hess, "numpy")
    f_grad = sp.lambdify([q], grad, "numpy")
    f_force = sp.lambdify([q, f0], force, "numpy")
    f_cor = sp.lambdify([q, qd], coriolis, "numpy")
    return SymbolicChain(
        kinetic=kinetic, potential=potential,
        mass=lambda x: np.asarray(f_mass(list(x)), dtype=float),
        stiffness=lambda x: np.asarray(f_hess(list(x)), dtype=float),
        gradient=lambda x: np.asarray(f_grad(list(x)), dtype=float).ravel(),
        force=lambda x, f: np.asarray(f_force(list(x), f), dtype=float).ravel(),
        coriolis=lambda x, xd: np.asarray(f_cor(list(x), list(xd)), dtype=float).ravel(),
    )
