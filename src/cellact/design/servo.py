"""The servo loop a design is meant to run in (Sec. V-C): ``[servo]`` in the design file."""

from __future__ import annotations

from dataclasses import dataclass

from cellact.design.fields import check_fields, choice, text

__all__ = ["Servo"]


@dataclass(frozen=True)
class Servo:
    """A compensator C(s) (a rational expression in s), and the loop it closes.

    The expression is checked where the file is read (:mod:`cellact.design.compensator`
    parses it, without ``eval``).
    """

    compensator: str = text('C(s), e.g. "(30*s + 1)/s^4 * 1e9/(0.006*s + 1)^3"')
    input: str = choice("the plant input C drives", ("force", "voltage"), default="force")
    output: str = text("the measured output: output, load or load_J (default: the wing, "
                       "load_1, with a flapping wing)", default="")

    def __post_init__(self) -> None:
        check_fields(self)
        from cellact.design.compensator import parse_compensator
        from cellact.errors import DesignError

        try:
            parse_compensator(self.compensator)
        except DesignError as exc:
            raise DesignError(f"compensator = {self.compensator!r}: {exc}") from None
