"""The chain of outermost units in series and the whole design."""

from __future__ import annotations

from dataclasses import dataclass, field

from cellact.design.drive import Damping, Drive
from cellact.design.fields import check_fields, count
from cellact.design.load import Load
from cellact.design.lumped import LumpedUnit
from cellact.design.rhombus import RhombusLayer
from cellact.design.servo import Servo
from cellact.design.stack import PZTStack
from cellact.errors import DesignError

__all__ = ["Chain", "Design", "Layer"]

Layer = RhombusLayer | LumpedUnit


@dataclass(frozen=True)
class Chain:
    """N identical outermost units connected in series along the output axis (the paper's N_2)."""

    units: int = count("outermost units in series", "N_2", default=1)

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class Design:
    """A cellular PZT actuator: a stack, nested layers around it, a chain of the outermost units.

    ``layers[0]`` is layer 1, the innermost: a rhombus holding stacks, or a
    :class:`LumpedUnit` that stands for a commercial amplified stack. Each
    following layer is a rhombus holding units of the layer before it.
    ``load`` is what the chain drives at its output (:mod:`cellact.design.load`).
    """

    name: str
    stack: PZTStack
    layers: tuple[Layer, ...]
    chain: Chain = field(default_factory=Chain)
    drive: Drive = field(default_factory=Drive)
    damping: Damping = field(default_factory=Damping)
    description: str = ""
    load: Load | None = None
    servo: Servo | None = None
    #: What the design is a model of: a key of :data:`cellact.paper.REFERENCES`, or "" for
    #: a design of the user's own (no paper comparisons are made for it).
    reference: str = ""

    def __post_init__(self) -> None:
        from cellact.paper import REFERENCES

        if self.reference and self.reference not in REFERENCES:
            raise DesignError(f"reference = {self.reference!r}: expected one of "
                              f"{', '.join(map(repr, REFERENCES))} (what the paper describes), "
                              "or no reference key for a design of your own")
        if not self.layers:
            raise DesignError("layers: expected at least one layer (a [layer1] table)")
        for k, layer in enumerate(self.layers, start=1):
            if not isinstance(layer, RhombusLayer | LumpedUnit):
                raise DesignError(f"layer{k}: expected a RhombusLayer or LumpedUnit, "
                                  f"got {type(layer).__name__}")
            if isinstance(layer, LumpedUnit) and k > 1:
                raise DesignError(
                    f"layer{k}.kind = 'lumped': a lumped unit hides what is inside it, so it "
                    "can only be layer1"
                )
        self.suspended_masses  # noqa: B018  (raises if a suspended mass cannot be derived)

    @property
    def depth(self) -> int:
        """Number of layers K."""
        return len(self.layers)

    @property
    def outermost(self) -> Layer:
        """The layer whose units make up the chain."""
        return self.layers[-1]

    @property
    def unit_masses(self) -> tuple[float, ...]:
        """Mass of one unit of each layer, innermost first, kg."""
        masses: list[float] = []
        suspended = self.suspended_masses
        for k, layer in enumerate(self.layers):
            if layer.kind == "lumped":
                masses.append(layer.mass)
            else:
                m_p = suspended[k]
                assert m_p is not None
                masses.append(layer.frame_mass + m_p)
        return tuple(masses)

    @property
    def suspended_masses(self) -> tuple[float | None, ...]:
        """m_p of each rhombus layer (``None`` for a lumped layer), kg.

        A rhombus that does not state ``suspended_mass`` suspends the units inside
        it: their count times the mass of one of them.
        """
        out: list[float | None] = []
        inner_mass = self.stack.mass
        for k, layer in enumerate(self.layers, start=1):
            if layer.kind == "lumped":
                out.append(None)
                inner_mass = layer.mass
                continue
            if layer.suspended_mass is not None:
                m_p = layer.suspended_mass
            elif inner_mass is not None:
                m_p = layer.units_inside * inner_mass
            else:
                raise DesignError(
                    f"layer{k}.suspended_mass: missing; give it, or give stack.mass so that it "
                    "can be derived from the stacks inside"
                )
            out.append(m_p)
            inner_mass = layer.frame_mass + m_p
        return tuple(out)

    @property
    def mass(self) -> float:
        """Mass of the whole chain, kg."""
        return self.chain.units * self.unit_masses[-1]
