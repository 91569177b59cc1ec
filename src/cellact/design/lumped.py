"""A layer known only by its measured outputs, such as a commercial amplified stack."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

from cellact.design.fields import Spec, check_fields, choice, quantity

__all__ = ["LumpedUnit"]


@dataclass(frozen=True)
class LumpedUnit:
    """An amplified unit given by its datasheet: free displacement, blocked force, mass.

    The paper's first layer is such a unit (Sec. IV-A): a Cedrat amplified stack
    with 80 µm of free displacement along its output axis. Its free displacement
    and blocked force are those at the stack's maximum voltage; the unit is
    modelled as a Thevenin source (free displacement in series with
    :attr:`stiffness`) that scales linearly with the voltage.

    ``output_motion`` says whether the output axis contracts or extends when the
    voltage rises. A rhombus (or Cedrat APA) shell around an expanding stack
    contracts along its output axis.
    """

    kind: ClassVar[Literal["lumped"]] = "lumped"
    alternate: ClassVar[dict[str, object]] = {
        "keys": {"stiffness": Spec("output stiffness (instead of blocked_force)", "stiffness")},
        "replaces": ("blocked_force",),
        "build": "from_stiffness",
    }

    free_displacement: float = quantity("small_length", "free displacement at the maximum voltage")
    blocked_force: float = quantity("force", "blocked force at the maximum voltage "
                                    "(or give `stiffness`)")
    mass: float = quantity("mass", "mass of one unit")
    length: float | None = quantity("length", "length along the output axis (optional)",
                                    default=None)
    output_motion: str = choice("how the output moves as the voltage rises",
                                ("contracts", "extends"), default="contracts")

    def __post_init__(self) -> None:
        check_fields(self)

    @classmethod
    def from_stiffness(cls, free_displacement: float, stiffness: float, mass: float,
                       length: float | None = None, output_motion: str = "contracts") -> LumpedUnit:
        """A lumped unit stated by its free displacement and output stiffness."""
        return cls(free_displacement=free_displacement,
                   blocked_force=stiffness * free_displacement, mass=mass, length=length,
                   output_motion=output_motion)

    @property
    def stiffness(self) -> float:
        """Output stiffness = blocked force / free displacement, N/m."""
        return self.blocked_force / self.free_displacement

    @property
    def output_sign(self) -> int:
        """+1 if the output extends as the voltage rises, -1 if it contracts."""
        return 1 if self.output_motion == "extends" else -1
