"""Loads on the output of the chain (link 4 of the top unit): Sec. V-A and the usual cases.

Every kind of load is a preset of one mechanical network, :class:`LoadNetwork`: a lever
of ratio r (the load's attachment moves r Δr4), a rigid mass moving with the attachment,
a spring and a damper from the attachment to ground, and a chain of masses hanging from
the attachment by springs and dampers. The models see only the network.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from cellact.design.fields import check_fields, number, quantities, quantity
from cellact.errors import DesignError

__all__ = ["LoadNetwork", "FlappingWingLoad", "MassLoad", "SpringLoad", "ChainLoad", "Load",
           "LOAD_KINDS"]


@dataclass(frozen=True)
class LoadNetwork:
    """The general load, SI. ``chain`` lists (mass, stiffness, damping) outward from the
    attachment: each mass hangs from the one before (the first from the attachment)."""

    lever: float = 1.0
    mass: float = 0.0
    ground_stiffness: float = 0.0
    ground_damping: float = 0.0
    chain: tuple[tuple[float, float, float], ...] = ()


def _lever() -> float:
    return number("displacement ratio: the load moves lever x Δr4 (default 1)", "r",
                  check="positive", default=1.0)


@dataclass(frozen=True)
class FlappingWingLoad:
    """The flapping-wing test system of Sec. V-A (Fig. 9): a coupling mass on link 4 and a
    wing mass on a spring (and an optional damper) from it."""

    kind: ClassVar[str] = "flapping_wing"
    coupling_mass: float = quantity("mass", "coupling mass on link 4", "m_c")
    wing_mass: float = quantity("mass", "moving wing mass", "m_w")
    wing_stiffness: float = quantity("stiffness", "wing spring", "k_w")
    wing_damping: float = quantity("damping", "wing damper, the linear aerodynamic drag "
                                   "(optional)", "b_w", check="nonnegative", default=0.0)
    wing_drag: float = quantity("quadratic_damping", "quadratic aerodynamic drag of the wing, "
                                "force c_2 |v| v on its velocity (optional)", "c_2",
                                check="nonnegative", default=0.0)
    lever: float = _lever()

    def __post_init__(self) -> None:
        check_fields(self)

    def network(self) -> LoadNetwork:
        """The general network of this load."""
        return LoadNetwork(lever=self.lever, mass=self.coupling_mass,
                           chain=((self.wing_mass, self.wing_stiffness, self.wing_damping),))


@dataclass(frozen=True)
class MassLoad:
    """A rigid mass moving with the output."""

    kind: ClassVar[str] = "mass"
    mass: float = quantity("mass", "rigid mass on the output")
    lever: float = _lever()

    def __post_init__(self) -> None:
        check_fields(self)

    def network(self) -> LoadNetwork:
        """The general network of this load."""
        return LoadNetwork(lever=self.lever, mass=self.mass)


@dataclass(frozen=True)
class SpringLoad:
    """A spring (and damper) from the output to ground."""

    kind: ClassVar[str] = "spring"
    stiffness: float = quantity("stiffness", "spring to ground")
    damping: float = quantity("damping", "damper to ground (optional)", check="nonnegative",
                              default=0.0)
    lever: float = _lever()

    def __post_init__(self) -> None:
        check_fields(self)

    def network(self) -> LoadNetwork:
        """The general network of this load."""
        return LoadNetwork(lever=self.lever, ground_stiffness=self.stiffness,
                           ground_damping=self.damping)


@dataclass(frozen=True)
class ChainLoad:
    """A chain of masses, springs and dampers hanging from the output."""

    kind: ClassVar[str] = "chain"
    masses: tuple[float, ...] = quantities("mass", "masses, outward from the output")
    stiffnesses: tuple[float, ...] = quantities("stiffness", "spring before each mass")
    dampings: tuple[float, ...] | None = quantities(
        "damping", "damper before each mass (optional)", check="nonnegative", default=None)
    lever: float = _lever()

    def __post_init__(self) -> None:
        check_fields(self)
        n = len(self.masses)
        for name in ("stiffnesses", "dampings"):
            value = getattr(self, name)
            if value is not None and len(value) != n:
                raise DesignError(f"{name}: {len(value)} values; expected one for each of the "
                                  f"{n} masses")

    def network(self) -> LoadNetwork:
        """The general network of this load."""
        dampings = self.dampings or (0.0,) * len(self.masses)
        return LoadNetwork(lever=self.lever, chain=tuple(zip(self.masses, self.stiffnesses,
                                                             dampings, strict=True)))


Load = FlappingWingLoad | MassLoad | SpringLoad | ChainLoad
LOAD_KINDS: dict[str, type] = {cls.kind: cls for cls in (FlappingWingLoad, MassLoad,
                                                         SpringLoad, ChainLoad)}
