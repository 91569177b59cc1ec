"""The lumped parameters of one outermost unit, as the dynamic model of Sec. III sees it."""

from __future__ import annotations

from dataclasses import dataclass

from cellact.design.chain import Design
from cellact.design.rhombus import RhombusLayer
from cellact.errors import ModelError
from cellact.statics.performance import StaticsResult, analyze_statics

__all__ = ["UnitParameters", "unit_parameters", "derived_force_per_volt"]


@dataclass(frozen=True)
class UnitParameters:
    """SI parameters of one second-layer unit (Table I's symbols).

    ``k_a`` and ``k_c`` are the torsional stiffnesses of one apex and one corner hinge
    (eq. 2); ``k_x`` and ``k_y`` the lumped springs at each end of the suspended mass
    (Fig. 4b); ``force_per_volt`` the gain of the force source f0 at each corner, and
    ``drive_sign`` +1 when a rising voltage makes the units inside push the corners apart
    (f0 > 0, the paper's sign), -1 when they pull them together (contracting units).
    ``hinge_damping`` and ``suspension_damping`` are the viscous dashpots of the
    ``viscous`` damping model (zero otherwise).
    """

    theta0: float
    l1: float
    m1: float
    m2: float
    m4: float
    I1: float
    m_p: float
    k_a: float
    k_c: float
    k_x: float
    k_y: float
    force_per_volt: float
    drive_sign: int = 1
    hinge_damping: float = 0.0
    suspension_damping: float = 0.0

    @property
    def unit_mass(self) -> float:
        """4 m_1 + 2 m_2 + 2 m_4 + m_p: links 0-4 on both sides and the suspended mass, kg."""
        return 4 * self.m1 + 2 * self.m2 + 2 * self.m4 + self.m_p


def derived_force_per_volt(design: Design, statics: StaticsResult | None = None) -> float:
    r"""f0 per volt that gives the units inside their free displacement, N/V.

    :math:`f_0/V = k_x \delta_{in} / (2 V_{max})`, with :math:`\delta_{in}` the free
    displacement of the units inside along the input axis at :math:`V_{max}` (the
    linear stiffness network of :mod:`cellact.statics`); see :class:`cellact.design.Drive`.
    ``statics`` is the design's statics, when the caller has them already.
    """
    outer = design.outermost
    assert isinstance(outer, RhombusLayer)
    top = (statics or analyze_statics(design)).layers[-1]
    assert top.input is not None
    return outer.k_x * abs(top.input.compliant_linear) / (2 * design.stack.max_voltage)


def unit_parameters(design: Design) -> UnitParameters:
    """The parameters of the chain's units, from the design's outermost layer.

    Raises
    ------
    ModelError
        When the outermost layer is a lumped unit, which has no rhombus dynamics.
    """
    outer = design.outermost
    if not isinstance(outer, RhombusLayer):
        raise ModelError("the dynamic model needs a rhombus as the outermost layer; "
                         f"layer{design.depth} is a lumped unit")
    m_p = design.suspended_masses[-1]
    assert m_p is not None
    statics = analyze_statics(design)
    f_per_v = design.drive.force_per_volt
    if f_per_v is None:
        f_per_v = derived_force_per_volt(design, statics)
    viscous = design.damping.model == "viscous"
    inner = statics.layers[-2:-1]
    drive_sign = 1 if not inner or inner[0].output.compliant_linear >= 0 else -1
    return UnitParameters(
        theta0=outer.theta0, l1=outer.oblique_link_length, m1=outer.oblique_link_mass,
        m2=outer.side_link_mass, m4=outer.output_link_mass, I1=outer.oblique_link_inertia,
        m_p=m_p, k_a=outer.k_a, k_c=outer.k_c, k_x=outer.k_x, k_y=outer.k_y,
        force_per_volt=f_per_v, drive_sign=drive_sign,
        hinge_damping=design.damping.hinge if viscous else 0.0,
        suspension_damping=design.damping.suspension if viscous else 0.0,
    )
