r"""The fast numeric model of a chain of N rhombus units (Sec. III-B), linear in N.

Generalized coordinates are the paper's
:math:`q = [\varphi_1, y_{p1}, \dots, \varphi_N, y_{pN}]`. Everything is evaluated from
per-unit quantities, vectorised over the units, without symbolic work. The derivation,
and each difference from the printed eqs. (4)-(9), is in ``docs/dynamics.md`` and
``docs/paper-errata.md``.

Kinetic energy
    Unit :math:`i` has base velocity :math:`V_i = \sum_{s<i} a_s\dot\varphi_s`,
    :math:`a_s = 2 l_1\cos(\theta_0+\varphi_s)` (the first sum of eq. 4). In the local
    velocities :math:`w_i = (V_i, \dot\varphi_i, \dot y_{pi})` its co-energy is
    :math:`\tfrac12 w_i^T B(\varphi_i) w_i` with (true energy convention)

    .. math::
        B = \begin{bmatrix} M_u & M_u l_1 c & m_p \\ M_u l_1 c & J(\varphi) & m_p l_1 c \\
            m_p & m_p l_1 c & m_p \end{bmatrix},\quad
        J = l_1^2\left[m_1(1+4c^2) + 2m_2 + 4m_4c^2 + m_p c^2\right] + 4I_1,

    :math:`c = \cos(\theta_0+\varphi)`, :math:`M_u = 4m_1+2m_2+2m_4+m_p`.
Potential energy
    .. math:: V = \sum_i 2(k_a+k_c)\varphi_i^2
        + k_x l_1^2(\cos(\theta_0+\varphi_i)-\cos\theta_0)^2 + k_y y_{pi}^2

    (eq. 7 with its missing square restored).
Generalized force
    :math:`Q_{\varphi_i} = -2 f_0 l_1\sin(\theta_0+\varphi_i)`: the sources at both corners
    (eq. 8 counts one).

The mass matrix :math:`M(q)` is dense in q (every unit carries those above it), but its
product with a vector costs O(N) (:meth:`ChainModel.mass_matvec`). In the junction
coordinates :math:`z = [Y_2, y_{p1}, Y_3, y_{p2}, \dots, Y_{N+1}, y_{pN}]`, where
:math:`Y_{i+1}` is the displacement of the top of unit i, each unit touches only its own
and its neighbour's junction, so :math:`M_z` and :math:`K_z` are banded (half-bandwidth 3)
and the forward dynamics is one banded Cholesky solve: O(N).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sps
from numpy.typing import NDArray
from scipy.linalg.lapack import dpbsv as _pbsv
from scipy.optimize import brentq

from cellact.design.load import LoadNetwork
from cellact.dynamics.parameters import (
    UnitParameters,
    cell_matrices,
    inertia_terms,
    rotation_stiffness,
    source_stiffness,
)
from cellact.errors import ModelError

__all__ = ["ChainModel", "BANDWIDTH", "load_stamps"]

Array = NDArray[np.float64]

#: Upper half-bandwidth of the junction-coordinate matrices.
BANDWIDTH = 3


class ChainModel:
    """N identical units in series, base grounded, top free.

    Parameters
    ----------
    params : UnitParameters
        One unit's parameters.
    units : int
        N, the number of units.
    load : LoadNetwork, optional
        What the top junction drives: its rigid mass (times lever²) joins the top
        junction; its chain of masses adds one coordinate each after the units',
        ``load_1`` ... ``load_K`` (absolute displacements); its springs and dampers are
        linear (:meth:`load_stiffness`, :meth:`load_damping`).
    """

    def __init__(self, params: UnitParameters, units: int,
                 load: LoadNetwork | None = None) -> None:
        if units < 1:
            raise ModelError(f"units = {units}: expected a positive whole number")
        self.p = params
        self.n = units
        self.load = load
        self.extra = 0 if load is None else len(load.chain)
        self.nq = 2 * units
        self.ndof = 2 * units + self.extra
        self.top_mass = 0.0 if load is None else load.lever**2 * load.mass
        masses = () if load is None else tuple(m for m, _, _ in load.chain)
        self._assembly = _Assembly(units, masses)
        self._load_k, self._load_c = self._load_matrices()
        p = params
        # J(θ) = j_const + j_cos2 cos²θ and dJ/dφ = dj_coef cosθ sinθ (see inertia)
        self._j_const, self._j_cos2 = inertia_terms(p)
        self._dj_coef = -2 * self._j_cos2
        self._sin0, self._cos0 = math.sin(p.theta0), math.cos(p.theta0)
        self._k_hinges = 4 * (p.k_a + p.k_c)
        self._k_x2 = 2 * p.k_x * p.l1**2
        self._f_scale = 2 * p.l1
        # EᵀBE without its J/a² part, for u = (Y_i, Y_{i+1}, y_pi)
        rest_mass, _ = cell_matrices(p)
        self._const_mass = rest_mass - rest_mass[0, 0] * _PATTERN

    # ----- geometry and per-unit terms -------------------------------------------------
    def _cs(self, phi: Array) -> tuple[Array, Array]:
        th = self.p.theta0 + phi
        return np.cos(th), np.sin(th)

    def split(self, q: Array) -> tuple[Array, Array]:
        """(φ, y_p) from q, each shape (N,)."""
        q = np.asarray(q, dtype=float)
        return q[0::2], q[1::2]

    def inertia(self, phi: Array) -> tuple[Array, Array]:
        """Local inertia B(φ_i) and its derivative dB/dφ_i, each (N, 3, 3)."""
        p = self.p
        c, s = self._cs(phi)
        mu = p.unit_mass
        b = np.empty((self.n, 3, 3))
        db = np.zeros((self.n, 3, 3))
        b[:, 0, 0] = mu
        b[:, 0, 1] = b[:, 1, 0] = mu * p.l1 * c
        b[:, 0, 2] = b[:, 2, 0] = p.m_p
        b[:, 1, 1] = self._j_const + self._j_cos2 * c**2
        b[:, 1, 2] = b[:, 2, 1] = p.m_p * p.l1 * c
        b[:, 2, 2] = p.m_p
        db[:, 0, 1] = db[:, 1, 0] = -mu * p.l1 * s
        db[:, 1, 1] = self._dj_coef * c * s
        db[:, 1, 2] = db[:, 2, 1] = -p.m_p * p.l1 * s
        return b, db

    def _local_velocities(self, q: Array, qd: Array) -> tuple[Array, Array]:
        phi, _ = self.split(q)
        phid, yd = self.split(qd)
        a = 2 * self.p.l1 * self._cs(phi)[0]
        top = np.cumsum(a * phid)  # V_{i+1}, (N,)
        base = np.concatenate(([0.0], top[:-1]))
        return np.stack([base, phid, yd], axis=1), top

    # ----- energies, M(q), K(q), Q(q) --------------------------------------------------
    def kinetic_energy(self, q: Array, qd: Array) -> float:
        """T(q, q̇), true energy, J."""
        w, top = self._local_velocities(q, qd)
        b, _ = self.inertia(self.split(q)[0])
        return float(0.5 * np.einsum("ni,nij,nj->", w, b, w) + 0.5 * self.top_mass * top[-1]**2)

    def mass_matvec(self, q: Array, v: Array) -> Array:
        """M(q) v in O(N): the generalized momenta ∂T/∂q̇ at q̇ = v."""
        phi, _ = self.split(q)
        w, top = self._local_velocities(q, v)
        b, _ = self.inertia(phi)
        mom = np.einsum("nij,nj->ni", b, w)  # (N, 3): P_V, P_phi, P_y
        above = np.cumsum(mom[::-1, 0])[::-1]  # sum over units i >= r of P_V
        carried = np.concatenate((above[1:], [0.0])) + self.top_mass * top[-1]
        a = 2 * self.p.l1 * self._cs(phi)[0]
        out = np.empty(self.nq)
        out[0::2] = mom[:, 1] + a * carried
        out[1::2] = mom[:, 2]
        return out

    def mass_matrix(self, q: Array) -> Array:
        """Dense M(q), (2N, 2N), T = ½ q̇ᵀ M q̇ (built from O(N) products; O(N²) memory)."""
        eye = np.eye(self.nq)
        return np.column_stack([self.mass_matvec(q, eye[:, j]) for j in range(self.nq)])

    def potential_energy(self, q: Array) -> float:
        """V(q) of the flexures and lumped springs, J."""
        p = self.p
        phi, y = self.split(q)
        c, _ = self._cs(phi)
        dc = c - math.cos(p.theta0)
        return float(np.sum(2 * (p.k_a + p.k_c) * phi**2 + p.k_x * p.l1**2 * dc**2
                            + p.k_y * y**2))

    def potential_gradient(self, q: Array) -> Array:
        """∂V/∂q, (2N,)."""
        p = self.p
        phi, y = self.split(q)
        c, s = self._cs(phi)
        out = np.empty(self.nq)
        out[0::2] = 4 * (p.k_a + p.k_c) * phi - 2 * p.k_x * p.l1**2 * (c - math.cos(p.theta0)) * s
        out[1::2] = 2 * p.k_y * y
        return out

    def stiffness(self, q: Array) -> sps.csr_matrix:
        """K(q) = ∂²V/∂q², block diagonal, sparse (2N, 2N)."""
        phi, _ = self.split(q)
        diag = np.empty(self.nq)
        diag[0::2] = rotation_stiffness(self.p, phi)
        diag[1::2] = 2 * self.p.k_y
        return sps.diags(diag).tocsr()

    def generalized_force(self, q: Array, f0: float) -> Array:
        """Q(q) of the sources f0 at both corners of every unit, (2N,)."""
        phi, _ = self.split(q)
        out = np.zeros(self.nq)
        out[0::2] = -2 * f0 * self.p.l1 * self._cs(phi)[1]
        return out

    def force_stiffness(self, q: Array, f0: float) -> sps.csr_matrix:
        """-∂Q/∂q: the stiffness the sources add about a biased point, sparse (2N, 2N)."""
        phi, _ = self.split(q)
        diag = np.zeros(self.nq)
        diag[0::2] = source_stiffness(self.p, phi, f0)
        return sps.diags(diag).tocsr()

    def equilibrium(self, f0: float) -> Array:
        """Static equilibrium q* under a constant f0 (every unit alike, y_p = 0).

        A spring to ground in the load carries the force k r² Y_top through every unit;
        the chain masses of a load carry none at rest.
        """
        p = self.p
        c0 = math.cos(p.theta0)

        k_top = 0.0 if self.load is None else self.load.lever**2 * self.load.ground_stiffness

        def residual(phi: float) -> float:
            c, s = math.cos(p.theta0 + phi), math.sin(p.theta0 + phi)
            top = self.n * 2 * p.l1 * (s - math.sin(p.theta0))  # every unit alike
            return (4 * (p.k_a + p.k_c) * phi - 2 * p.k_x * p.l1**2 * (c - c0) * s
                    + 2 * f0 * p.l1 * s + k_top * top * 2 * p.l1 * c)

        if f0 == 0:
            phi = 0.0
        else:
            end = -p.theta0 if f0 > 0 else math.pi / 2 - p.theta0
            if residual(0.0) * residual(end) > 0:
                raise ModelError(f"f0 = {f0:.4g} N drives the rhombus past "
                                 f"{'flat' if f0 > 0 else 'square'}: no equilibrium")
            phi = brentq(residual, *sorted((0.0, end)), xtol=1e-15, rtol=1e-15)
        q = np.zeros(self.nq)
        q[0::2] = phi
        return q

    # ----- the load -----------------------------------------------------------------
    def _load_matrices(self) -> tuple[sps.csr_matrix, sps.csr_matrix]:
        """Stiffness and damping of the load network in z, sparse (ndof, ndof)."""
        k = sps.lil_matrix((self.ndof, self.ndof))
        c = sps.lil_matrix((self.ndof, self.ndof))
        if self.load is not None:
            for row, col, k_value, c_value in load_stamps(self.load, self.n):
                k[row, col] += k_value
                c[row, col] += c_value
        return k.tocsr(), c.tocsr()

    def load_stiffness(self) -> sps.csr_matrix:
        """K of the load's springs in z (also part of :meth:`junction_stiffness`)."""
        return self._load_k

    def load_damping(self) -> sps.csr_matrix:
        """C of the load's dampers in z."""
        return self._load_c

    def load_energy(self, z: Array, zd: Array) -> float:
        """Kinetic energy of the load's chain masses and potential of its springs, J."""
        e = 0.5 * float(z @ (self._load_k @ z))
        if self.load is not None:
            masses = np.array([m for m, _, _ in self.load.chain])
            e += 0.5 * float(np.sum(masses * zd[2 * self.n:] ** 2))
        return e

    # ----- junction coordinates -----------------------------------------------------
    def junctions(self, q: Array) -> Array:
        """z from q: Y_{i+1} = Σ_{s≤i} 2 l1 (sin(θ0+φ_s) - sin θ0), interleaved with y_pi;
        the load's coordinates (if any) at zero."""
        phi, y = self.split(q)
        z = np.zeros(self.ndof)
        z[0:2 * self.n:2] = np.cumsum(2 * self.p.l1 * (self._cs(phi)[1]
                                                       - math.sin(self.p.theta0)))
        z[1:2 * self.n:2] = y
        return z

    def from_junctions(self, z: Array) -> Array:
        """q from z (exact): φ_i = asin(sin θ0 + (Y_{i+1} - Y_i)/(2 l1)) - θ0."""
        z = np.asarray(z, dtype=float)[: 2 * self.n]
        d = np.diff(np.concatenate(([0.0], z[0::2])))
        arg = math.sin(self.p.theta0) + d / (2 * self.p.l1)
        if np.any(np.abs(arg) >= 1):
            raise ModelError("a unit's oblique links passed 90 degrees: the motion is outside "
                             "the model")
        q = np.empty(2 * self.n)
        q[0::2] = np.arcsin(arg) - self.p.theta0
        q[1::2] = z[1::2]
        return q

    def junction_map(self, q: Array) -> sps.csr_matrix:
        """∂q/∂z at q, sparse (2N, ndof): δφ_i = (δY_{i+1} - δY_i) / a_i."""
        phi, _ = self.split(q)
        inv_a = 1.0 / (2 * self.p.l1 * self._cs(phi)[0])
        rows, cols, vals = [], [], []
        i = np.arange(self.n)
        rows += [2 * i, 2 * i[1:], 2 * i + 1]
        cols += [2 * i, 2 * i[1:] - 2, 2 * i + 1]
        vals += [inv_a, -inv_a[1:], np.ones(self.n)]
        return sps.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                      np.concatenate(cols))),
                              shape=(2 * self.n, self.ndof))

    def _local_maps(self, phi: Array) -> Array:
        """E (u̇ -> w) for every unit, (N, 3, 3); u = (Y_i, Y_{i+1}, y_pi)."""
        a = 2 * self.p.l1 * self._cs(phi)[0]
        e = np.zeros((self.n, 3, 3))
        e[:, 0, 0] = 1.0
        e[:, 1, 0], e[:, 1, 1] = -1.0 / a, 1.0 / a
        e[:, 2, 2] = 1.0
        return e

    def junction_mass(self, q: Array) -> Array:
        """M_z(q) in upper banded storage, (BANDWIDTH + 1, 2N)."""
        phi, _ = self.split(q)
        c, _ = self._cs(phi)
        j = self._j_const + self._j_cos2 * c * c
        return self._assembly.mass(j / (2 * self.p.l1 * c) ** 2, self._const_mass,
                                   self.top_mass)

    def junction_stiffness(self, q: Array, f0: float = 0.0) -> Array:
        """K_z at a static equilibrium q (with sources f0), upper banded storage.

        .. math:: K_z = J^T (K_q - \\partial Q/\\partial q) J
            + \\sum_i r_i\\,\\partial^2\\varphi_i/\\partial z^2 + K_{load},

        J = ∂q/∂z, with :math:`r_i = \\partial V/\\partial\\varphi_i - Q_{\\varphi_i}` the
        unit's share of a force carried through the chain (zero without
        a spring to ground) and :math:`\\partial^2\\varphi/\\partial d^2 = 2 l_1\\sin\\theta/a^3`
        for the unit's stroke d.
        """
        phi, _ = self.split(q)
        e = self._local_maps(phi)
        k = (self.stiffness(q) + self.force_stiffness(q, f0)).diagonal()
        c, s = self._cs(phi)
        a = 2 * self.p.l1 * c
        carried = (self.potential_gradient(q) - self.generalized_force(q, f0))[0::2]
        local_k = np.zeros((self.n, 3, 3))
        local_k[:, 1, 1] = k[0::2]
        local_k[:, 2, 2] = k[1::2]
        geometric = carried * 2 * self.p.l1 * s / a**3  # r_i ∂²φ_i/∂d²
        local_u = (np.einsum("nki,nkl,nlj->nij", e, local_k, e)
                   + geometric[:, None, None] * _PATTERN)
        ab = self._assembly.matrix(local_u, 0.0)
        coo = sps.triu(self._load_k).tocoo()
        ab[BANDWIDTH + coo.row - coo.col, coo.col] += coo.data
        return ab

    def junction_cell(self, q: Array, f0: float = 0.0) -> tuple[Array, Array]:
        """One unit's (M, K) in u = (Y_i, Y_{i+1}, y_pi) at an equilibrium where all units
        are alike, (3, 3) each."""
        return cell_matrices(self.p, float(self.split(q)[0][0]), f0)

    def junction_force(self, q: Array) -> Array:
        """∂z-components of the unit sources, per newton of f0: Jᵀ ∂Q/∂f0, (2N,)."""
        phi, _ = self.split(q)
        e = self._local_maps(phi)
        local_q = np.zeros((self.n, 3))
        local_q[:, 1] = -2 * self.p.l1 * self._cs(phi)[1]
        return self._assembly.vector(np.einsum("nki,nk->ni", e, local_q))

    def accelerations(self, z: Array, zd: Array, f0: float,
                      damping_force: Array | None = None) -> Array:
        r"""z̈ of the nonlinear equations of motion, O(N).

        Lagrange's equations in z, unit by unit. With the local velocities
        :math:`w = E\dot u = (V, \dot\varphi, \dot y)` of u = (Y_i, Y_{i+1}, y_pi)
        (:math:`\dot\varphi = (\dot Y_{i+1} - \dot Y_i)/a`, :math:`a = 2l_1\cos\theta`) and
        :math:`\dot E\dot u = \tan\theta\,\dot\varphi^2 e_\varphi`, the terms in
        :math:`\tan\theta\,\dot\varphi\,p_\varphi` cancel and each unit contributes

        .. math:: E^T B E\,\ddot u + E^T h = 0,\quad
                  h = \tan\theta\,\dot\varphi^2 B e_\varphi + \dot\varphi B' w
                  - \tfrac12 (w^T B' w) e_\varphi + \Pi_\varphi e_\varphi + \Pi_y e_y,

        Π being the potential less the work of the sources, with the hinge and
        suspension dashpots added. Writing :math:`J = j_0 + j_2\cos^2\theta`, the
        velocity terms of h cancel except
        :math:`h_\varphi \ni j_0\tan\theta\, \dot\varphi^2`. Because :math:`B_{V\varphi}/a = M_u/2`
        and
        :math:`B_{\varphi y}/a = m_p/2`, :math:`E^T B E` has constant entries except
        :math:`J/a^2` (:meth:`junction_mass`). ``damping_force`` is an extra
        generalized force in z (a linear damping C ż) that opposes the motion.
        """
        p = self.p
        n2 = self.nq
        top, yd = zd[0:n2:2], zd[1:n2:2]
        base = np.empty_like(top)
        base[0] = 0.0
        base[1:] = top[:-1]
        ytop = z[0:n2:2]
        d = ytop.copy()
        d[1:] -= ytop[:-1]
        sin_t = self._sin0 + d / (2 * p.l1)
        if np.abs(sin_t).max() >= 1.0:
            raise ModelError("a unit's oblique links passed 90 degrees: the motion is outside "
                             "the model")
        cos_t = np.sqrt(1.0 - sin_t * sin_t)
        a = (2 * p.l1) * cos_t
        phid = (top - base) / a
        j_over_a2 = (self._j_const + self._j_cos2 * (cos_t * cos_t)) / (a * a)
        # With J = j_const + j_cos2 cos²θ the velocity terms reduce to
        # h_V = 0, h_y = 0 and h_φ = j_const tanθ φ̇²: see docs/dynamics.md.
        h_phi = (self._j_const * phid * phid * sin_t / cos_t
                 + self._k_hinges * (np.arcsin(sin_t) - p.theta0)
                 + (self._f_scale * f0 - self._k_x2 * (cos_t - self._cos0)) * sin_t
                 + 8 * p.hinge_damping * phid)
        h_y = 2 * p.k_y * z[1:n2:2] + 2 * p.suspension_damping * yd
        force = self._assembly.vector_from(h_phi / a, -h_phi / a, -h_y)
        if self.load is not None:
            force -= self._load_k @ z + self._load_c @ zd
        if damping_force is not None:
            force = force - damping_force
        ab = self._assembly.mass(j_over_a2, self._const_mass, self.top_mass)
        _, x, info = _pbsv(ab, force[:, None], lower=0, overwrite_ab=1, overwrite_b=1)
        if info:
            raise ModelError("the mass matrix lost positive definiteness: a unit is at 90 deg")
        return x[:, 0]


def load_stamps(net: LoadNetwork, units: int) -> list[tuple[int, int, object, object]]:
    """The load network's springs and dampers as (row, col, stiffness, damping) entries in z.

    The top junction is z[2N-2]; the chain masses of the network follow the units',
    z[2N + j]. The attachment moves r Y_top (r the lever), so a spring k to ground adds
    r²k at the top, and the first chain spring couples r Y_top to its mass. Values may
    be arrays over a batch of designs.
    """
    top = 2 * units - 2
    r = net.lever
    stamps: list[tuple[int, int, object, object]] = [
        (top, top, r * r * net.ground_stiffness, r * r * net.ground_damping)]
    prev, scale = top, r
    for j, (_, kj, cj) in enumerate(net.chain):
        idx = 2 * units + j
        stamps += [(prev, prev, scale * scale * kj, scale * scale * cj), (idx, idx, kj, cj),
                   (prev, idx, -scale * kj, -scale * cj), (idx, prev, -scale * kj, -scale * cj)]
        prev, scale = idx, 1.0
    return stamps


_PATTERN = np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])


class _Assembly:
    """Scatter of per-unit 3x3 blocks (u = Y_i, Y_{i+1}, y_pi) into banded z-matrices."""

    def __init__(self, units: int, load_masses: tuple[float, ...] = ()) -> None:
        n = units
        self.ndof = 2 * n + len(load_masses)
        self.load_masses = np.array(load_masses, dtype=float)
        i = np.arange(n)
        self.glob = np.stack([2 * i - 2, 2 * i, 2 * i + 1], axis=1)  # (N, 3); -2: grounded Y_1
        unit, al, be = np.meshgrid(i, np.arange(3), np.arange(3), indexing="ij")
        r, c = self.glob[unit, al], self.glob[unit, be]
        keep = (r >= 0) & (c >= 0) & (r <= c)
        self.unit, self.al, self.be = unit[keep], al[keep], be[keep]
        self.flat = (BANDWIDTH + r[keep] - c[keep]) * self.ndof + c[keep]
        vkeep = self.glob >= 0
        self.vunit, self.valpha = np.nonzero(vkeep)
        self.vflat = self.glob[vkeep]
        self.top = BANDWIDTH * self.ndof + (2 * n - 2)
        self.extra_diag = BANDWIDTH * self.ndof + 2 * n + np.arange(len(load_masses))
        self._pattern_w = _PATTERN[self.al, self.be]
        self._const: Array | None = None
        self._const_w = np.zeros(0)

    def matrix(self, local: Array, top_mass: float) -> Array:
        """Upper banded storage of Σ Pᵀ local P (+ a mass at the top junction)."""
        weights = local[self.unit, self.al, self.be]
        ab = np.bincount(self.flat, weights, minlength=(BANDWIDTH + 1) * self.ndof)
        ab[self.top] += top_mass
        return ab.reshape(BANDWIDTH + 1, self.ndof).astype(float)

    def mass(self, j_over_a2: Array, const: Array, top_mass: float) -> Array:
        """Banded M_z from the per-unit J/a² (N,) and the constant part of EᵀBE (3, 3).

        EᵀBE = const + (J/a²) [[1, -1, 0], [-1, 1, 0], [0, 0, 0]].
        """
        if self._const is not const:
            self._const, self._const_w = const, const[self.al, self.be]
        weights = self._const_w + self._pattern_w * j_over_a2[self.unit]
        ab = np.bincount(self.flat, weights, minlength=(BANDWIDTH + 1) * self.ndof)
        ab[self.top] += top_mass
        ab[self.extra_diag] += self.load_masses
        return np.asarray(ab, dtype=float).reshape(BANDWIDTH + 1, self.ndof)

    def vector_from(self, f_base: Array, f_top: Array, f_y: Array) -> Array:
        """Σ Pᵀ (f_base, f_top, f_y): per-unit forces on Y_i, Y_{i+1}, y_pi, each (N,)."""
        n2 = len(f_top) * 2
        out = np.zeros(self.ndof)
        out[0:n2:2] = f_top
        out[1:n2:2] = f_y
        out[0:n2 - 2:2] += f_base[1:]
        return out

    def vector(self, local: Array) -> Array:
        """Σ Pᵀ local for per-unit vectors (N, 3)."""
        return np.bincount(self.vflat, local[self.vunit, self.valpha],
                           minlength=self.ndof).astype(float)
