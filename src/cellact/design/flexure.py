"""The flexure hinge: a leaf that acts as a revolute joint with a torsional spring (eq. 2)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cellact.design.fields import check_fields, quantity
from cellact.errors import DesignError
from cellact.units import format_quantity

__all__ = ["FlexureHinge"]


@dataclass(frozen=True)
class FlexureHinge:
    r"""A leaf flexure of a rhombus apex or corner.

    Parameters
    ----------
    modulus : float
        Elastic modulus E of the rhombus material, Pa.
    width : float
        Out-of-plane width b of the leaf (Table I's "rhombus width"), m.
    thickness : float
        Leaf thickness t_f, m. Must be less than ``length``.
    length : float
        Leaf length L_f (Table I's "flexure zone length"), m.
    yield_strength : float, optional
        Yield strength of the material, Pa, for the stress check.
    """

    modulus: float = quantity("modulus", "elastic modulus of the rhombus material", "E")
    width: float = quantity("length", "out-of-plane width of the leaf", "b")
    thickness: float = quantity("length", "leaf thickness", "t_f")
    length: float = quantity("length", "leaf length along the link", "L_f")
    yield_strength: float | None = quantity("stress", "yield strength (optional)", "σ_y",
                                            default=None)

    #: Constraints between values: (name, predicate, what breaking it means). The file
    #: reader raises on them; a batch masks the points that break them.
    constraints: ClassVar[tuple] = (
        ("thickness", lambda h: h.thickness < h.length,
         "a flexure thickness not less than its length is not a flexure"),
    )

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.constraints[0][1](self):
            raise DesignError(
                f"thickness = {format_quantity(self.thickness, 'length', 6)}: expected less than "
                f"the flexure length ({format_quantity(self.length, 'length', 6)}); a leaf "
                "as thick as it is long is not a flexure"
            )

    @property
    def torsional_stiffness(self) -> float:
        r"""Torsional stiffness :math:`k = E b t_f^3 / (12 L_f)` of eq. (2), N·m/rad."""
        return self.modulus * self.width * self.thickness**3 / (12.0 * self.length)

    @property
    def axial_stiffness(self) -> float:
        r"""Axial stiffness :math:`E b t_f / L_f` of the leaf along the link, N/m."""
        return self.modulus * self.width * self.thickness / self.length

    def bending_stress(self, rotation: float) -> float:
        r"""Maximum bending stress for a rotation of the hinge, Pa.

        A leaf bent to a uniform curvature :math:`\kappa = \alpha / L_f` carries the moment
        :math:`M = k \alpha` and its surface stress is

        .. math:: \sigma = \frac{6 M}{b t_f^2} = \frac{E t_f |\alpha|}{2 L_f}.
        """
        return self.modulus * self.thickness * np.abs(rotation) / (2.0 * self.length)

    @property
    def yield_rotation(self) -> float | None:
        """Rotation at which the surface stress reaches the yield strength, rad."""
        if self.yield_strength is None:
            return None
        return 2.0 * self.length * self.yield_strength / (self.modulus * self.thickness)
