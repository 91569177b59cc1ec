"""How the actuator is driven and damped: design-level tables ``[drive]`` and ``[damping]``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from cellact.design.fields import check_fields, choice, number, numbers, quantity
from cellact.errors import DesignError

__all__ = ["Drive", "Damping", "DAMPING_MODELS"]


@dataclass(frozen=True)
class Drive:
    r"""The voltage-to-force path of the dynamic model.

    ``force_per_volt`` is the gain :math:`f_0/V` of the force source :math:`f_0` that the
    units inside the outermost rhombus apply at each of its two corners, in parallel with
    the spring :math:`k_x` at that corner (Sec. III-A, Fig. 4b). When it is not given it is
    derived so that the two corner elements, in series across the rhombus, give the units
    inside their own free displacement :math:`\delta_{in}` (along the input axis, at
    :math:`V_{max}`): each corner's source stretches its :math:`k_x` by
    :math:`f_0/k_x = \delta_{in}/2`, so

    .. math:: \frac{f_0}{V} = \frac{k_x\,\delta_{in}}{2\,V_{max}}.

    The paper's prototype uses :math:`f_0 \approx 0.062\,V_{in}` (Sec. IV-B): 3.08 N at 50 V,
    from "a rhombus input stiffness of 0.04 N/µm"; its file states that value.
    """

    force_per_volt: float | None = quantity("force_per_volt", "force source f0 per volt at each "
                                            "corner (default: Norton force of the units inside)",
                                            "f0/V", default=None)

    def __post_init__(self) -> None:
        check_fields(self)


DAMPING_MODELS = ("modal", "rayleigh", "viscous", "none")


@dataclass(frozen=True)
class Damping:
    r"""Damping of the linear and nonlinear models (the paper's model is undamped).

    ``model`` chooses one of:

    ``modal`` (default)
        the ratio
        :math:`\zeta` = ``ratio`` in every mode, or :math:`\zeta_k` = ``mode_ratios[k-1]``
        in the lowest modes k = 1, 2, ... and ``ratio`` above them,
        :math:`C = M\Phi\, \mathrm{diag}(2\zeta\omega_k)\,\Phi^T M` with mass-normalised modes
        :math:`\Phi`;
        the default 1 % is a small value typical of bronze and steel flexures;
    ``rayleigh``
        :math:`C = \alpha M + \beta K` with ``alpha`` (1/s) and ``beta`` (s);
    ``viscous``
        dashpots at the flexures: ``hinge`` (N·m·s/rad at each of the eight hinges) and
        ``suspension`` (N·s/m at each end of the suspended mass, beside each k_y);
    ``none``
        undamped, as in the paper.
    """

    model: str = choice("damping model", DAMPING_MODELS, default="modal")
    ratio: float = number("modal damping ratio (modal)", "ζ", default=0.01)
    mode_ratios: tuple[float, ...] | None = numbers(
        "damping ratios of the lowest modes, in order (modal; the others take ratio)", "ζ_k",
        default=None, fill="ratio")
    alpha: float = quantity("rate", "mass-proportional coefficient (rayleigh)", "α",
                            check="nonnegative", default=0.0)
    beta: float = quantity("time", "stiffness-proportional coefficient (rayleigh)", "β",
                           check="nonnegative", default=0.0)
    hinge: float = quantity("rotational_damping", "viscous damping of each hinge (viscous)",
                            "c_h", check="nonnegative", default=0.0)
    suspension: float = quantity("damping", "viscous damping beside each k_y (viscous)", "c_y",
                                 check="nonnegative", default=0.0)

    #: Constraints between values (see :class:`cellact.design.flexure.FlexureHinge`).
    constraints: ClassVar[tuple] = (
        ("ratio", lambda d: d.ratio < 1, "a modal damping ratio must be below 1"),
    )

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.constraints[0][1](self):
            raise DesignError(f"ratio = {self.ratio!r}: expected a modal damping ratio below 1")
        for k, value in enumerate(self.mode_ratios or ()):
            if value >= 1:
                raise DesignError(f"mode_ratios[{k}] = {value!r}: expected a modal damping "
                                  "ratio below 1")
