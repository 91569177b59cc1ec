"""The PZT stack: a force source in parallel with a stiffness (paper eq. 3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from cellact.design.fields import Spec, check_fields, number, part, quantity
from cellact.design.hysteresis import StackHysteresis

__all__ = ["PZTStack"]


@dataclass(frozen=True)
class PZTStack:
    r"""A piezoelectric stack, by its datasheet values at the maximum voltage.

    Eq. (3) of the paper models the stack as

    .. math:: f_{pzt} = k_{pzt} (\beta V - \Delta x_{pzt}), \qquad \beta = N_{film} d_{33},

    so that the blocked force is :math:`k_{pzt}\beta V_{max}` and the free
    displacement :math:`\beta V_{max}`. The stack is stored by those two
    measured values and the maximum voltage; :attr:`stiffness` and
    :attr:`displacement_per_volt` are derived. Use :meth:`from_films` for the
    second way of stating a stack (stiffness, film count, d33).
    """

    alternate: ClassVar[dict[str, object]] = {
        "keys": {
            "stiffness": Spec("stack stiffness k_pzt (with film_count and d33)", "stiffness",
                              "k_pzt"),
            "film_count": Spec("number of films N_film", None, "N_film", "positive", "count"),
            "d33": Spec("piezoelectric coefficient d33", "piezo_coefficient", "d_33"),
        },
        "replaces": ("blocked_force", "free_displacement"),
        "build": "from_films",
    }

    blocked_force: float = quantity("force", "blocked force at the maximum voltage",
                                    "f_pzt^block")
    free_displacement: float = quantity("small_length", "free displacement at the maximum voltage",
                                        "Δx_pzt^free")
    max_voltage: float = quantity("voltage", "maximum continuous voltage", "V_max")
    mass: float | None = quantity("mass", "mass of one stack (optional)", default=None)
    length: float | None = quantity("length", "length along its axis (optional, for its strain)",
                                    default=None)
    capacitance: float | None = quantity(
        "capacitance", "free (low-frequency) capacitance of one stack, from its datasheet "
        "(optional; needed for the electrical port)", "C_p", default=None)
    dielectric_loss_tangent: float = number("dielectric loss tangent tan δ_e (default 0)",
                                            "tan δ_e", default=0.0)
    mechanical_loss_tangent: float = number("mechanical loss tangent tan δ_m (default 0)",
                                            "tan δ_m", default=0.0)
    hysteresis: StackHysteresis | None = part(
        "Prandtl-Ishlinskii hysteresis between voltage and free displacement (optional "
        "[stack.hysteresis] table)", default=None)

    def __post_init__(self) -> None:
        check_fields(self)

    @classmethod
    def from_films(cls, stiffness: float, film_count: int, d33: float, max_voltage: float,
                   **others: object) -> PZTStack:
        """A stack from its stiffness k_pzt, film count N_film and d33 (eq. 3); ``others``
        are the remaining fields (mass, length, capacitance, ...)."""
        beta = film_count * d33
        return cls(blocked_force=stiffness * beta * max_voltage,
                   free_displacement=beta * max_voltage, max_voltage=max_voltage,
                   **others)  # type: ignore[arg-type]

    @property
    def stiffness(self) -> float:
        """k_pzt = blocked force / free displacement, in N/m."""
        return self.blocked_force / self.free_displacement

    @property
    def displacement_per_volt(self) -> float:
        """β = N_film d33 = free displacement / V_max, in m/V."""
        return self.free_displacement / self.max_voltage

    @property
    def strain(self) -> float | None:
        """Free strain at V_max (free displacement / length), when the length is known."""
        return None if self.length is None else self.free_displacement / self.length
