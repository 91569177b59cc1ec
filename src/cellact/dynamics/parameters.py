"""The lumped parameters of one outermost unit, as the dynamic model of Sec. III sees it.

Every function takes a design or a :class:`~cellact.design.batch.DesignBatch`; the
parameters are then floats or arrays over the batch (struct of arrays), and the per-unit
terms of the equations of motion below are written once for both.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cellact.design.batch import DesignBatch
from cellact.design.chain import Design
from cellact.errors import ModelError
from cellact.statics.lumped import lumped_elements

__all__ = ["UnitParameters", "unit_parameters", "derived_force_per_volt", "inertia_terms",
           "rotation_stiffness", "source_stiffness", "UnitCell", "unit_cell", "cell_matrices"]


@dataclass(frozen=True)
class UnitParameters:
    """SI parameters of one second-layer unit (Table I's symbols); floats or arrays.

    ``k_a`` and ``k_c`` are the torsional stiffnesses of one apex and one corner hinge
    (eq. 2); ``k_x`` and ``k_y`` the lumped springs at each end of the suspended mass
    (Fig. 4b); ``force_per_volt`` the gain of the force source f0 at each corner, and
    ``drive_sign`` +1 when a rising voltage makes the units inside push the corners apart
    (f0 > 0, the paper's sign), -1 when they pull them together (contracting units).
    ``hinge_damping`` and ``suspension_damping`` are the viscous dashpots of the
    ``viscous`` damping model (zero otherwise).
    """

    theta0: Any
    l1: Any
    m1: Any
    m2: Any
    m4: Any
    I1: Any
    m_p: Any
    k_a: Any
    k_c: Any
    k_x: Any
    k_y: Any
    force_per_volt: Any
    drive_sign: Any = 1
    hinge_damping: Any = 0.0
    suspension_damping: Any = 0.0

    @property
    def unit_mass(self) -> Any:
        """4 m_1 + 2 m_2 + 2 m_4 + m_p: links 0-4 on both sides and the suspended mass, kg."""
        return 4 * self.m1 + 2 * self.m2 + 2 * self.m4 + self.m_p


def derived_force_per_volt(design: Design | DesignBatch) -> Any:
    r"""f0 per volt that gives the units inside their free displacement, N/V.

    :math:`f_0/V = k_x \delta_{in} / (2 V_{max})`, with :math:`\delta_{in}` the free
    displacement of the units inside along the input axis at :math:`V_{max}` (the
    linear stiffness network of :mod:`cellact.statics`; see :mod:`cellact.statics.lumped`
    and :class:`cellact.design.Drive`).
    """
    return lumped_elements(_view(design)).derived_force_per_volt


def _view(design: Design | DesignBatch) -> DesignBatch:
    return design if isinstance(design, DesignBatch) else DesignBatch(design)


def unit_parameters(design: Design | DesignBatch, drive: bool = True) -> UnitParameters:
    """The parameters of the chain's units, from the design's outermost layer.

    ``k_x``, ``k_y`` and ``force_per_volt`` are the design's where it gives them, else
    derived from the layers inside (:func:`cellact.statics.lumped.lumped_elements`).
    With ``drive=False`` the source is left out (``force_per_volt`` NaN): what the
    natural frequencies at rest need.

    Raises
    ------
    ModelError
        When the outermost layer is a lumped unit, which has no rhombus dynamics.
    """
    d = _view(design)
    outer = d.outermost
    if outer.kind != "rhombus":
        raise ModelError("the dynamic model needs a rhombus as the outermost layer; "
                         f"layer{d.depth} is a lumped unit")
    m_p = d.suspended_masses[-1]
    elements = lumped_elements(d)
    f_per_v: Any = np.nan
    drive_sign: Any = 1
    if drive:
        f_per_v = elements.force_per_volt
        drive_sign = np.where(elements.inner_free_displacement >= 0, 1, -1)
    viscous = d.damping.model == "viscous"
    params = UnitParameters(
        theta0=outer.theta0, l1=outer.oblique_link_length, m1=outer.oblique_link_mass,
        m2=outer.side_link_mass, m4=outer.output_link_mass, I1=outer.oblique_link_inertia,
        m_p=m_p, k_a=outer.k_a, k_c=outer.k_c, k_x=elements.k_x, k_y=elements.k_y,
        force_per_volt=f_per_v, drive_sign=drive_sign,
        hinge_damping=d.damping.hinge if viscous else 0.0,
        suspension_damping=d.damping.suspension if viscous else 0.0,
    )
    if isinstance(design, DesignBatch):
        return params
    return UnitParameters(**{k: int(v) if k == "drive_sign" else float(v)  # one design: floats
                             for k, v in params.__dict__.items()})


# ----- per-unit terms of the equations of motion (docs/dynamics.md) ------------------------
def inertia_terms(p: UnitParameters) -> tuple[Any, Any]:
    r"""(j_0, j_2) of the rotational inertia :math:`J(\theta) = j_0 + j_2\cos^2\theta`:
    :math:`j_0 = l_1^2(m_1 + 2m_2) + 4I_1`, :math:`j_2 = l_1^2(4m_1 + 4m_4 + m_p)`."""
    return (p.l1**2 * (p.m1 + 2 * p.m2) + 4 * p.I1,
            p.l1**2 * (4 * p.m1 + 4 * p.m4 + p.m_p))


def rotation_stiffness(p: UnitParameters, phi: Any) -> Any:
    r""":math:`\partial^2 V/\partial\varphi^2` of one unit: the hinges and the two k_x springs,
    :math:`4(k_a+k_c) + 2k_x l_1^2(\sin^2\theta - (\cos\theta - \cos\theta_0)\cos\theta)`."""
    th = p.theta0 + phi
    return _rotation_stiffness(p, np.cos(th), np.sin(th), phi)


def _rotation_stiffness(p: UnitParameters, c: Any, s: Any, phi: Any) -> Any:
    # at rest (phi = 0, the common case of a sweep) cos θ - cos θ0 is exactly zero
    at_rest = np.ndim(phi) == 0 and phi == 0
    dc = 0.0 if at_rest else c - np.cos(p.theta0)
    return 4 * (p.k_a + p.k_c) + 2 * p.k_x * p.l1**2 * (s * s - dc * c)


def source_stiffness(p: UnitParameters, phi: Any, f0: Any) -> Any:
    r""":math:`-\partial Q_\varphi/\partial\varphi = 2 f_0 l_1\cos\theta`: the stiffness the
    sources add about a biased point."""
    return 2 * f0 * p.l1 * np.cos(p.theta0 + phi)


@dataclass(frozen=True)
class UnitCell:
    r"""One unit's mass and stiffness in u = (Y_i, Y_{i+1}, y_pi), by their distinct entries.

    With :math:`P = [[1,-1,0],[-1,1,0],[0,0,0]]` and :math:`e_3 = (0, 0, 1)`,

    .. math:: M_u = \begin{bmatrix} 0 & M/2 & m_p/2\\ M/2 & 0 & m_p/2\\
              m_p/2 & m_p/2 & m_p\end{bmatrix} + j\,P,\qquad
              K_u = k\,P + 2k_y\,e_3e_3^T,

    M the unit mass, :math:`j = J/a^2` and :math:`k = k_\varphi/a^2`, :math:`a = 2l_1\cos\theta`
    (docs/dynamics.md, junction coordinates). Each entry a float or an array over a batch.
    """

    j: Any
    half_mass: Any
    half_suspended: Any
    suspended: Any
    k: Any
    k_suspension: Any

    @classmethod
    def from_dense(cls, mass: Any, stiffness: Any) -> UnitCell:
        """The cell of dense (M_u, K_u), shape (..., 3, 3), of the structure above."""
        return cls(j=mass[..., 0, 0], half_mass=mass[..., 0, 1] + mass[..., 0, 0],
                   half_suspended=mass[..., 0, 2], suspended=mass[..., 2, 2],
                   k=stiffness[..., 0, 0], k_suspension=stiffness[..., 2, 2])

    def mass(self) -> Any:
        """M_u, shape (..., 3, 3)."""
        return self._dense(self.j, self.half_mass - self.j, self.half_suspended,
                           self.suspended)

    def stiffness(self) -> Any:
        """K_u, shape (..., 3, 3)."""
        return self._dense(self.k, -self.k, 0.0, self.k_suspension)

    @staticmethod
    def _dense(diagonal: Any, coupling: Any, side: Any, last: Any) -> Any:
        shape = np.broadcast_shapes(*(np.shape(v) for v in (diagonal, coupling, side, last)))
        out = np.zeros(shape + (3, 3))
        out[..., 0, 0] = out[..., 1, 1] = diagonal
        out[..., 0, 1] = out[..., 1, 0] = coupling
        out[..., 0, 2] = out[..., 2, 0] = out[..., 1, 2] = out[..., 2, 1] = side
        out[..., 2, 2] = last
        return out


def unit_cell(p: UnitParameters, phi: Any = 0.0, f0: Any = 0.0) -> UnitCell:
    r"""One unit's :class:`UnitCell` at an equilibrium where every unit turns by ``phi``
    under the sources ``f0``: :math:`j = J/a^2`, :math:`k` = (:func:`rotation_stiffness` +
    :func:`source_stiffness`) / :math:`a^2`."""
    th = p.theta0 + phi
    c, s = np.cos(th), np.sin(th)
    a2 = 4 * p.l1 * p.l1 * c * c
    j0, j2 = inertia_terms(p)
    k_phi = _rotation_stiffness(p, c, s, phi)
    if np.ndim(f0) or f0 != 0:
        k_phi = k_phi + source_stiffness(p, phi, f0)
    return UnitCell(j=(j0 + j2 * c * c) / a2, half_mass=p.unit_mass / 2,
                    half_suspended=p.m_p / 2, suspended=p.m_p, k=k_phi / a2,
                    k_suspension=2 * p.k_y)


def cell_matrices(p: UnitParameters, phi: Any = 0.0, f0: Any = 0.0) -> tuple[Any, Any]:
    """One unit's dense (M_u, K_u), shape (..., 3, 3): :class:`UnitCell` at (phi, f0)."""
    cell = unit_cell(p, phi, f0)
    return cell.mass(), cell.stiffness()
