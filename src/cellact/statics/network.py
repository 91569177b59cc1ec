r"""The stiffness network through the layers: Thevenin sources and the rhombus two-port.

Every cell (a stack, a lumped unit, a rhombus with its units inside) is seen at
its output as a Thevenin source: a free displacement :math:`\delta` (proportional
to the voltage) behind a stiffness :math:`k`. Units combine as springs do:
:math:`n_s` in series and :math:`n_p` such strings in parallel give
:math:`\delta' = n_s\delta`, :math:`k' = n_p k / n_s`.

The rhombus with flexure hinges is treated by the energy method, the approach
of the published rhombus-amplifier models with hinge compliance (N. Lobontiu
and E. Garcia, *Computers & Structures* 81 (2003) 2797-2810; M. Ling et al.,
*Smart Mater. Struct.* 25 (2016) 075022), reduced to the two deformations a
symmetric rhombus allows: the rotation :math:`\varphi` of all four oblique links
(bending the four apex and four corner hinges, :math:`K_h = 4(k_a + k_c)`) and the
elongation :math:`e` of each oblique link (the axial compliance of its two
hinges, :math:`E b t_f / L_f` each, and of its rigid section). With the link
angle :math:`\theta = \theta_0 + \varphi`,

.. math::
    \Delta x = 2[(l_1 + e)\cos\theta - l_1\cos\theta_0], \quad
    \Delta y = 2[(l_1 + e)\sin\theta - l_1\sin\theta_0],\\
    U = \tfrac12 K_h \varphi^2 + \tfrac12 (4 k_{ax}) e^2
        + \tfrac12 k_{in} (\Delta x - \delta_{in})^2,

where the last term is the Thevenin source of the units inside, acting across
the two corners. The linear network is this energy to second order at rest
(:func:`port_stiffness`); the large-stroke free displacement minimises it with
the exact trigonometry (:func:`free_output`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from cellact.design.rhombus import RhombusLayer

__all__ = [
    "Source",
    "combine",
    "hinge_rotation_stiffness",
    "link_axial_stiffness",
    "port_stiffness",
    "linear_output",
    "FreeStroke",
    "free_output",
]


@dataclass(frozen=True)
class Source:
    """A Thevenin source: free displacement (signed, + extends) and output stiffness (N/m)."""

    free_displacement: float
    stiffness: float

    @property
    def blocked_force(self) -> float:
        """k δ, signed like the free displacement, N."""
        return self.stiffness * self.free_displacement

    def scaled(self, factor: float) -> Source:
        """The same source with its free displacement scaled (a lower voltage)."""
        return Source(self.free_displacement * factor, self.stiffness)


def combine(unit: Source, in_series: int, in_parallel: int = 1) -> Source:
    """``in_parallel`` strings of ``in_series`` identical units."""
    return Source(unit.free_displacement * in_series, unit.stiffness * in_parallel / in_series)


def hinge_rotation_stiffness(layer: RhombusLayer) -> float:
    r""":math:`K_h = 4(k_a + k_c)`: four apex and four corner hinges turn by :math:`\varphi`."""
    return 4.0 * (layer.k_a + layer.k_c)


def link_axial_stiffness(layer: RhombusLayer) -> float:
    r"""Axial stiffness :math:`k_{ax}` of an oblique link: hinges and rigid section in series.

    The rigid section counts only when ``oblique_link_thickness`` is given; it has
    length :math:`l_1 - L_{f,a} - L_{f,c}`, the flexure width as depth and the
    flexure's modulus.
    """
    compliance = 1.0 / layer.apex_hinge.axial_stiffness + 1.0 / layer.corner_hinge.axial_stiffness
    if layer.oblique_link_thickness is not None:
        rigid = layer.oblique_link_length - layer.apex_hinge.length - layer.corner_hinge.length
        area = layer.oblique_link_thickness * layer.depth
        compliance += rigid / (layer.flexure.modulus * area)
    return 1.0 / compliance


def _jacobian(layer: RhombusLayer) -> NDArray[np.float64]:
    """d(Δx, Δy)/d(φ, e) at rest."""
    l1, s, c = layer.oblique_link_length, math.sin(layer.theta0), math.cos(layer.theta0)
    return np.array([[-2 * l1 * s, 2 * c], [2 * l1 * c, 2 * s]])


def port_stiffness(layer: RhombusLayer) -> NDArray[np.float64]:
    r"""2x2 stiffness of the rhombus frame seen at its ports (Δx input, Δy output), N/m.

    :math:`K_{port} = J^{-T}\,\mathrm{diag}(K_h, 4k_{ax})\,J^{-1}` with :math:`J` the
    Jacobian of (Δx, Δy) in (φ, e) at rest.
    """
    j_inv = np.linalg.inv(_jacobian(layer))
    d = np.diag([hinge_rotation_stiffness(layer), 4.0 * link_axial_stiffness(layer)])
    return j_inv.T @ d @ j_inv


def linear_output(layer: RhombusLayer, inner: Source) -> Source:
    r"""Thevenin source at the rhombus output, linear network at rest.

    The inner source adds :math:`k_{in}` to the input diagonal and the force
    :math:`k_{in}\delta_{in}` at the input. The free output solves
    :math:`K u = f`; the output stiffness is the Schur complement
    :math:`K_{yy} - K_{yx}^2/K_{xx}`.
    """
    k = port_stiffness(layer)
    k[0, 0] += inner.stiffness
    u = np.linalg.solve(k, np.array([inner.stiffness * inner.free_displacement, 0.0]))
    stiffness = k[1, 1] - k[0, 1] ** 2 / k[0, 0]
    return Source(float(u[1]), float(stiffness))


@dataclass(frozen=True)
class FreeStroke:
    """Large-stroke free equilibrium of one rhombus.

    Attributes
    ----------
    output : float
        Output displacement Δy, signed (+ extends), m.
    input : float
        Input displacement Δx across the corners, m.
    rotation : float
        Link rotation φ from θ0, rad (every hinge turns by this much).
    elongation : float
        Elongation e of each oblique link, m.
    """

    output: float
    input: float
    rotation: float
    elongation: float


def free_output(layer: RhombusLayer, inner: Source) -> FreeStroke:
    r"""Free output of a rhombus driven by an inner source, with exact trigonometry.

    Minimises the energy of the module docstring. For a link rotation
    :math:`\varphi` the energy is quadratic in :math:`e`, whose optimum is

    .. math:: e = -\frac{c\,k_{in}(2 l_1 c - 2 l_1 c_0 - \delta_{in})}{2(k_{ax} + k_{in} c^2)},
              \quad c = \cos(\theta_0+\varphi),

    and the remaining stationarity condition
    :math:`K_h\varphi - 2 k_{in}(\Delta x - \delta_{in})(l_1+e)\sin\theta = 0` has one root
    between rest and flat (expanding input) or rest and square (contracting input),
    found by bracketing.
    """
    l1, th0 = layer.oblique_link_length, layer.theta0
    k_h, k_ax, k_in, delta = (hinge_rotation_stiffness(layer), link_axial_stiffness(layer),
                              inner.stiffness, inner.free_displacement)
    c0 = math.cos(th0)

    def state(phi: float) -> tuple[float, float, float]:
        c = math.cos(th0 + phi)
        e = -c * k_in * (2 * l1 * c - 2 * l1 * c0 - delta) / (2 * (k_ax + k_in * c * c))
        dx = 2 * ((l1 + e) * c - l1 * c0)
        return e, dx, c

    def gradient(phi: float) -> float:
        e, dx, _ = state(phi)
        return k_h * phi - 2 * k_in * (dx - delta) * (l1 + e) * math.sin(th0 + phi)

    end = -th0 if delta > 0 else math.pi / 2 - th0
    if delta == 0.0:
        phi = 0.0
    elif gradient(0.0) * gradient(end) > 0:
        phi = end  # the source overpowers the frame all the way to flat or square
    else:
        lo, hi = sorted((0.0, end))
        phi = brentq(gradient, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    e, dx, _ = state(phi)
    dy = 2 * ((l1 + e) * math.sin(th0 + phi) - l1 * math.sin(th0))
    return FreeStroke(output=dy, input=dx, rotation=phi, elongation=e)
