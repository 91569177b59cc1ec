"""A rhombus strain-amplification layer (paper Sec. II and Figs. 3-4)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np

from cellact.design.fields import check_fields, count, part, quantity
from cellact.design.flexure import FlexureHinge
from cellact.errors import DesignError
from cellact.units import format_quantity

__all__ = ["RhombusLayer"]


@dataclass(frozen=True)
class RhombusLayer:
    r"""One rhombus amplifier holding units of the layer below.

    The rhombus is described as in the paper's Fig. 4(a): a grounded base link 0,
    oblique links 1 and 3 of length :math:`l_1` at the angle :math:`\theta_0`
    from the input axis, side links 2 that carry the inner units, and the
    output link 4. Links 0 and 4 have the same mass :math:`m_4`; links 1 and 3
    the same mass :math:`m_1` and centroidal inertia :math:`I_1`. The units
    inside push on the two side links along the input axis; the output is the
    motion of link 4 along the output axis.

    Body dimensions follow eq. (1): ``body_width`` is :math:`l_a`, the body length
    along the input axis; ``body_length`` is :math:`l_b`, along the output axis
    (the paper's prototype: 13 mm). The out-of-plane depth is the flexure width b.

    ``k_x``, ``k_y`` and ``suspended_mass`` are the lumped elements of Fig. 4(b):
    the units inside seen by the dynamic model. ``suspended_mass`` defaults to the
    mass of the units inside; ``k_x`` and ``k_y`` to what the stiffness network of the
    layers inside gives (:mod:`cellact.statics.lumped`). Only the outermost layer's are
    used: the dynamic model is a chain of outermost units.
    """

    kind: ClassVar[Literal["rhombus"]] = "rhombus"

    units_in_series: int = count("units of the layer below in series along the input axis")
    theta0: float = quantity("angle", "angle of the oblique links from the input axis", "θ0",
                             check="acute")
    oblique_link_length: float = quantity("length", "length of the oblique links 1 and 3", "l_1")
    body_length: float = quantity("length", "body length along the output axis", "l_b")
    body_width: float = quantity("length", "body length along the input axis", "l_a")
    oblique_link_mass: float = quantity("mass", "mass of each oblique link (links 1 and 3)", "m_1")
    side_link_mass: float = quantity("mass", "mass of each side link (link 2)", "m_2")
    output_link_mass: float = quantity("mass", "mass of the output link 4 (and of base link 0)",
                                       "m_4")
    oblique_link_inertia: float = quantity("inertia",
                                           "centroidal moment of inertia of an oblique link",
                                           "I_1", check="nonnegative")
    flexure: FlexureHinge = part("apex flexures (and corner flexures unless corner_flexure "
                                 "is given)")
    k_x: float | None = quantity("stiffness", "lumped horizontal stiffness of the units inside "
                                 "at each corner (Fig. 4b; default: from the layers inside)",
                                 "k_x", default=None)
    k_y: float | None = quantity("stiffness", "lumped vertical stiffness of the units inside "
                                 "at each corner (Fig. 4b; default: k_x)", "k_y", default=None)
    units_in_parallel: int = count("parallel strings of units inside", default=1)
    corner_flexure: FlexureHinge | None = part("corner flexures, when they differ from the "
                                               "apex flexures", default=None)
    suspended_mass: float | None = quantity("mass", "suspended mass of the units inside "
                                            "(default: their mass)", "m_p", default=None)
    oblique_link_thickness: float | None = quantity(
        "length", "in-plane thickness of the oblique links' rigid section (default: rigid)",
        default=None)

    #: Constraints between values (see :class:`FlexureHinge`).
    constraints: ClassVar[tuple] = (
        ("oblique_link_length", lambda r: (r.oblique_link_thickness is None)
         | (r.oblique_link_length > r.flexure.length + r.corner_hinge.length),
         "the oblique links are not longer than the two flexures they hold"),
    )

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.constraints[0][1](self):
            raise DesignError(
                f"oblique_link_length = {format_quantity(self.oblique_link_length, 'length', 6)}:"
                " expected more than the two flexure lengths it holds "
                f"({format_quantity(self.flexure.length + self.corner_hinge.length, 'length', 6)})"
            )

    @property
    def apex_hinge(self) -> FlexureHinge:
        """The flexure at the apexes (links 0-1 and 3-4)."""
        return self.flexure

    @property
    def corner_hinge(self) -> FlexureHinge:
        """The flexure at the corners (links 1-2 and 2-3)."""
        return self.corner_flexure if self.corner_flexure is not None else self.flexure

    @property
    def k_a(self) -> float:
        """Torsional stiffness of an apex flexure, eq. (2), N·m/rad."""
        return self.apex_hinge.torsional_stiffness

    @property
    def k_c(self) -> float:
        """Torsional stiffness of a corner flexure, eq. (2), N·m/rad."""
        return self.corner_hinge.torsional_stiffness

    @property
    def depth(self) -> float:
        """Out-of-plane depth of the body: the flexure width b, m."""
        return self.flexure.width

    @property
    def aspect_ratio(self) -> float:
        """l_a / l_b of eq. (1)."""
        return self.body_width / self.body_length

    @property
    def displacement_gain(self) -> float:
        """Small-angle displacement amplification cot θ0 (Sec. II)."""
        return 1.0 / np.tan(self.theta0)

    @property
    def strain_gain(self) -> float:
        """Effective strain amplification g = (l_a/l_b) cot θ0, eq. (1)."""
        return self.aspect_ratio * self.displacement_gain

    @property
    def frame_mass(self) -> float:
        """Mass of the rhombus frame: 4 oblique links, 2 side links, links 0 and 4, kg."""
        return 4 * self.oblique_link_mass + 2 * self.side_link_mass + 2 * self.output_link_mass

    @property
    def units_inside(self) -> int:
        """Number of units of the layer below held by this rhombus."""
        return self.units_in_series * self.units_in_parallel
