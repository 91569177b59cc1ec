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

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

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

Array = NDArray[np.float64]

# Every function takes a rhombus layer (a RhombusLayer, or a DesignBatch view of one whose
# values are arrays over a batch) and works elementwise over the batch.


@dataclass(frozen=True)
class Source:
    """A Thevenin source: free displacement (signed, + extends) and output stiffness (N/m).

    Both may be arrays over a batch of designs.
    """

    free_displacement: Any
    stiffness: Any

    @property
    def blocked_force(self) -> Any:
        """k δ, signed like the free displacement, N."""
        return self.stiffness * self.free_displacement

    def scaled(self, factor: ArrayLike) -> Source:
        """The same source with its free displacement scaled (a lower voltage)."""
        return Source(self.free_displacement * factor, self.stiffness)


def combine(unit: Source, in_series: ArrayLike, in_parallel: ArrayLike = 1) -> Source:
    """``in_parallel`` strings of ``in_series`` identical units."""
    return Source(unit.free_displacement * in_series, unit.stiffness * in_parallel / in_series)


def hinge_rotation_stiffness(layer: Any) -> Any:
    r""":math:`K_h = 4(k_a + k_c)`: four apex and four corner hinges turn by :math:`\varphi`."""
    return 4.0 * (layer.k_a + layer.k_c)


def link_axial_stiffness(layer: Any) -> Any:
    r"""Axial stiffness :math:`k_{ax}` of an oblique link: hinges and rigid section in series.

    The rigid section counts only when ``oblique_link_thickness`` is given; it has
    length :math:`l_1 - L_{f,a} - L_{f,c}`, the flexure width as depth and the
    flexure's modulus.
    """
    apex, corner = layer.apex_hinge, layer.corner_hinge
    compliance = 1.0 / apex.axial_stiffness + 1.0 / corner.axial_stiffness
    if layer.oblique_link_thickness is not None:
        rigid = layer.oblique_link_length - apex.length - corner.length
        area = layer.oblique_link_thickness * layer.depth
        compliance = compliance + rigid / (layer.flexure.modulus * area)
    return 1.0 / compliance


def port_stiffness(layer: Any) -> tuple[Any, Any, Any]:
    r"""Stiffness of the rhombus frame at its ports (Δx input, Δy output): (K_xx, K_xy, K_yy).

    :math:`K_{port} = J^{-T}\,\mathrm{diag}(K_h, 4k_{ax})\,J^{-1}` with :math:`J` the
    Jacobian of (Δx, Δy) in (φ, e) at rest,

    .. math::
        J = \begin{bmatrix} -2 l_1 s & 2c \\ 2 l_1 c & 2 s\end{bmatrix},\quad
        J^{-1} = \begin{bmatrix} -s/2l_1 & c/2l_1 \\ c/2 & s/2\end{bmatrix},

    (:math:`s, c` of :math:`\theta_0`), so that
    :math:`K_{xx} = K_h s^2/4l_1^2 + k_{ax}c^2`, :math:`K_{xy} = (k_{ax} - K_h/4l_1^2)sc`,
    :math:`K_{yy} = K_h c^2/4l_1^2 + k_{ax}s^2`. N/m, each shaped like the batch.
    """
    s, c, _, k_phi, k_ax = _frame_terms(layer)
    return k_phi * s * s + k_ax * c * c, (k_ax - k_phi) * s * c, k_phi * c * c + k_ax * s * s


def _frame_terms(layer: Any) -> tuple[Any, Any, Any, Any, Any]:
    """(sin θ0, cos θ0, K_h, k_φ = K_h/4l_1², k_ax): what the port stiffness is made of."""
    k_h = hinge_rotation_stiffness(layer)
    return (np.sin(layer.theta0), np.cos(layer.theta0), k_h,
            k_h / (4 * layer.oblique_link_length**2), link_axial_stiffness(layer))


def linear_output(layer: Any, inner: Source) -> Source:
    r"""Thevenin source at the rhombus output, linear network at rest.

    The inner source adds :math:`k_{in}` to the input diagonal and the force
    :math:`k_{in}\delta_{in}` at the input. The free output solves :math:`K u = f`; the
    output stiffness is the Schur complement :math:`K_{yy} - K_{xy}^2/K_{xx}`.
    """
    _, free, stiffness = _linear_solution(layer, inner)
    return Source(free, stiffness)


def _linear_solution(layer: Any, inner: Source, terms: tuple[Any, ...] | None = None
                     ) -> tuple[Any, Any, Any]:
    r"""(Δx, Δy, output stiffness S) of the free linear network.

    With :math:`k_\varphi = K_h/4l_1^2`, :math:`K_{xx}` including :math:`k_{in}`, and
    :math:`K_{xx}S = K_{xx}K_{yy} - K_{xy}^2 = k_\varphi k_{ax} + k_{in}(k_\varphi c^2 +
    k_{ax}s^2) =: P` (expanded, so that no large terms cancel when the links are much
    stiffer axially than in bending):

    .. math:: S = P/K_{xx},\quad
              \Delta y = -(k_{ax} - k_\varphi)sc\,k_{in}\delta_{in}/P,\quad
              \Delta x = (k_\varphi c^2 + k_{ax}s^2)\,k_{in}\delta_{in}/P.
    """
    s, c, _, k_phi, k_ax = terms if terms is not None else _frame_terms(layer)
    k_in = inner.stiffness
    k_yy = k_phi * c * c + k_ax * s * s
    product = k_phi * k_ax + k_in * k_yy
    force = k_in * inner.free_displacement
    k_xx = k_phi * s * s + k_ax * c * c + k_in
    return k_yy * force / product, -(k_ax - k_phi) * s * c * force / product, product / k_xx


@dataclass(frozen=True)
class FreeStroke:
    """Large-stroke free equilibrium of one rhombus (each attribute shaped like the batch).

    Attributes
    ----------
    output : float or ndarray
        Output displacement Δy, signed (+ extends), m.
    input : float or ndarray
        Input displacement Δx across the corners, m.
    rotation : float or ndarray
        Link rotation φ from θ0, rad (every hinge turns by this much).
    elongation : float or ndarray
        Elongation e of each oblique link, m.
    overpowered : bool or ndarray
        The source drives the rhombus all the way to flat or square (no interior
        equilibrium).
    """

    output: Any
    input: Any
    rotation: Any
    elongation: Any
    overpowered: Any = False


class _Energy:
    r"""The energy of the module docstring minimised over e, as a function of φ.

    At a link rotation :math:`\varphi` the energy is quadratic in :math:`e`, whose
    optimum is

    .. math:: e = -\frac{c\,k_{in}(2 l_1 c - 2 l_1 c_0 - \delta_{in})}{2(k_{ax} + k_{in} c^2)},
              \quad c = \cos(\theta_0+\varphi).

    :meth:`gradient` is :math:`dU^*/d\varphi = U_\varphi` there (the envelope theorem),
    :math:`K_h\varphi - 2 k_{in}(\Delta x - \delta_{in})(l_1+e)\sin\theta`, and its
    derivative :math:`U_{\varphi\varphi} - U_{\varphi e}^2/U_{ee}` with
    :math:`U_{\varphi\varphi} = K_h + k_{in}[4(l_1+e)^2 s^2 - 2(\Delta x-\delta)(l_1+e)c]`,
    :math:`U_{\varphi e} = -2k_{in}s[2(l_1+e)c + \Delta x - \delta]`,
    :math:`U_{ee} = 4(k_{ax} + k_{in}c^2)`.
    """

    def __init__(self, layer: Any, inner: Source, k_h: Any, k_ax: Any,
                 shape: tuple[int, ...]) -> None:
        def flat(v: Any) -> Array:  # a value that varies, flattened; one that does not, 0-d
            a = np.asarray(v, dtype=float)
            return a if a.ndim == 0 else np.broadcast_to(a, shape).ravel()

        self.size = int(np.prod(shape))
        self.l1, self.th0 = flat(layer.oblique_link_length), flat(layer.theta0)
        self.k_h, self.k_ax = flat(k_h), flat(k_ax)
        self.k_in, self.delta = flat(inner.stiffness), flat(inner.free_displacement)
        self.c0 = np.cos(self.th0)

    @staticmethod
    def at(value: Array, i: Any) -> Array:
        """The values of the designs ``i`` (a value that does not vary, as it is)."""
        return value if value.ndim == 0 else value[i]

    def state(self, phi: Array, i: Any = slice(None)) -> tuple[Array, Array, Array, Array]:
        """(e, Δx, cos θ, sin θ) at rotations ``phi`` of the designs ``i``."""
        at = self.at
        l1, k_in, c0 = at(self.l1, i), at(self.k_in, i), at(self.c0, i)
        th = at(self.th0, i) + phi
        c, s = np.cos(th), np.sin(th)
        e = -c * k_in * (2 * l1 * (c - c0) - at(self.delta, i)) / (
            2 * (at(self.k_ax, i) + k_in * c * c))
        dx = 2 * ((l1 + e) * c - l1 * c0)
        return e, dx, c, s

    def gradient(self, phi: Array, i: Any = slice(None)) -> Array:
        """dU*/dφ at ``phi`` for the designs ``i``."""
        at = self.at
        e, dx, _, s = self.state(phi, i)
        return (at(self.k_h, i) * phi
                - 2 * at(self.k_in, i) * (dx - at(self.delta, i)) * (at(self.l1, i) + e) * s)

    def newton_step(self, phi: Array, i: Any) -> tuple[Array, Array, Array]:
        """(gradient, gradient / its derivative, the gradient's rounding noise) at ``phi``
        for the designs ``i``.

        The noise is that of the gradient's terms: K_h φ, and 2 k_in (Δx - δ)(l1 + e) sin θ,
        whose factor Δx - δ is itself a difference of terms of size δ.
        """
        at = self.at
        e, dx, c, s = self.state(phi, i)
        k_in, k_h, delta, l1 = at(self.k_in, i), at(self.k_h, i), at(self.delta, i), at(
            self.l1, i)
        arm, r = l1 + e, dx - delta
        g = k_h * phi - 2 * k_in * r * arm * s
        u_pp = k_h + k_in * (4 * arm * arm * s * s - 2 * r * arm * c)
        u_pe = -2 * k_in * s * (2 * arm * c + r)
        u_ee = 4 * (at(self.k_ax, i) + k_in * c * c)
        noise = 16 * np.finfo(float).eps * (np.abs(k_h * phi) + np.abs(2 * k_in * delta * l1))
        return g, g / (u_pp - u_pe * u_pe / u_ee), noise


def free_output(layer: Any, inner: Source, xtol: float = 1e-300,
                rtol: float = 4 * np.finfo(float).eps) -> FreeStroke:
    r"""Free output of a rhombus driven by an inner source, with exact trigonometry.

    Minimises the energy of the module docstring (:class:`_Energy`). The stationarity
    condition :math:`dU^*/d\varphi = 0` has one root between rest and flat (expanding
    input) or rest and square (contracting input); it is found for every design of the
    batch at once by Newton's method from the linear solution, kept inside the bracket
    (a step that would leave it bisects instead), to ``xtol + rtol |φ|`` or until the
    gradient is down to its rounding noise. Where the
    gradient keeps its sign over the whole bracket the source overpowers the frame and
    the rhombus stops at flat or square.
    """
    terms = _frame_terms(layer)
    _, _, k_h, _, k_ax = terms
    shape = np.broadcast_shapes(*(np.shape(v) for v in (
        layer.theta0, layer.oblique_link_length, inner.stiffness, inner.free_displacement,
        k_h, k_ax)))
    energy = _Energy(layer, inner, k_h, k_ax, shape)
    every = np.arange(energy.size)
    delta, th0 = np.broadcast_to(energy.delta, every.shape), energy.th0
    end = np.where(delta > 0, -th0, np.pi / 2 - th0)
    g0, g_end = energy.gradient(np.zeros(energy.size), every), energy.gradient(end, every)
    overpowered = (g0 * g_end > 0) & (delta != 0)
    phi = np.where(overpowered, end, 0.0)
    index = np.flatnonzero((delta != 0) & ~overpowered)
    # bracket ends where the gradient is negative (lo) and positive (hi)
    neg_at_rest = g0[index] < 0
    lo = np.where(neg_at_rest, 0.0, end[index])
    hi = np.where(neg_at_rest, end[index], 0.0)
    # start from the rigid links' exact rotation for the free input δ, scaled by the share
    # of it the linear network keeps: φ_lin / φ_rigid,lin with φ_lin = (-s0 Δx + c0 Δy)/2l1
    # and φ_rigid,lin = -δ / (2 l1 s0)
    dx_lin, dy_lin, _ = (energy.at(np.broadcast_to(np.asarray(v, dtype=float), shape).ravel(),
                                   index) for v in _linear_solution(layer, inner, terms))
    th0_s, l1_s, delta_s = energy.at(th0, index), energy.at(energy.l1, index), delta[index]
    s0, c0 = np.sin(th0_s), np.cos(th0_s)
    share = (-s0 * dx_lin + c0 * dy_lin) * s0 / -delta_s
    rigid = np.arccos(np.clip(c0 + delta_s / (2 * l1_s), 0.0, 1.0)) - th0_s
    x = np.clip(share * rigid, np.minimum(lo, hi), np.maximum(lo, hi))
    for _ in range(100):
        if index.size == 0:
            break
        g, step, noise = energy.newton_step(x, index)
        newton = x - step
        # converged: the step is below the tolerance, or the gradient down to its noise
        done = (np.abs(step) <= xtol + rtol * np.abs(newton)) | (np.abs(g) <= noise)
        lo, hi = np.where(g < 0, x, lo), np.where(g < 0, hi, x)
        inside = (newton - lo) * (newton - hi) < 0  # false for NaN
        new = np.where(done | inside, newton, 0.5 * (lo + hi))
        phi[index] = new
        x = new
        if done.any():
            going = ~done
            x, lo, hi, index = x[going], lo[going], hi[going], index[going]
    e, dx, c, s = energy.state(phi)
    dy = 2 * ((energy.l1 + e) * s - energy.l1 * np.sin(th0))
    dy, dx, e = (np.broadcast_to(v, every.shape) for v in (dy, dx, e))

    def shaped(v: Array) -> Any:
        out = v.reshape(shape)
        return out if shape else float(out)

    return FreeStroke(output=shaped(dy), input=shaped(dx), rotation=shaped(phi),
                      elongation=shaped(e),
                      overpowered=overpowered.reshape(shape) if shape else bool(overpowered[0]))

