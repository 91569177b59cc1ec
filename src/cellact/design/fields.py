"""Field metadata for design objects: one description drives checking, reading and writing.

Each design dataclass declares its fields with :func:`quantity`, :func:`count`,
:func:`choice` or :func:`part`. The metadata says what kind of physical quantity
a field is, the paper's symbol, and the range it must lie in. :func:`check_fields`
validates an object against it; :mod:`cellact.design.file` reads and writes
TOML from it. A new field is one line in its class.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from cellact.errors import DesignError
from cellact.units import KINDS, format_quantity, quote_value

__all__ = ["Spec", "quantity", "quantities", "count", "choice", "number", "numbers", "text",
           "part",
           "specs", "check_fields", "RANGES", "RANGE_CHECKS", "MAX_COUNT"]

#: Largest count (units in series, in parallel, in the chain, stack films). A larger one is
#: refused as out of range where it is read; what a long chain costs to analyse is estimated
#: by the analysis that runs it.
MAX_COUNT = 1_000_000

#: The ranges a value can be checked against, as said in an error.
RANGES = {
    "positive": "greater than zero",
    "nonnegative": "zero or more",
    "acute": "in (0 deg, 90 deg)",
}

#: The range predicates; they take floats or arrays (a batch checks every point at once).
RANGE_CHECKS = {
    "positive": lambda v: v > 0,
    "nonnegative": lambda v: v >= 0,
    "acute": lambda v: (v > 0) & (v < math.pi / 2),
}


@dataclass(frozen=True)
class Spec:
    """What a design field holds.

    Parameters
    ----------
    doc : str
        One line for the file format documentation.
    kind : str or None
        A key of :data:`cellact.units.KINDS` for a physical quantity; ``None``
        for counts, choices and nested parts.
    symbol : str
        The paper's symbol, if it has one.
    check : str or None
        ``"positive"``, ``"nonnegative"``, ``"acute"`` or ``None``.
    role : str
        ``"quantity"``, ``"quantities"``, ``"count"``, ``"choice"``, ``"number"``,
        ``"numbers"`` or
        ``"part"``.
    choices : tuple of str
        The allowed words of a choice.
    fill : str
        For a list of numbers: the field whose value each element past the list's end
        stands for (``Damping.mode_ratios`` continues with ``ratio``); "" for none.
    """

    doc: str
    kind: str | None = None
    symbol: str = ""
    check: str | None = "positive"
    role: str = "quantity"
    choices: tuple[str, ...] = ()
    fill: str = ""


def quantity(kind: str, doc: str, symbol: str = "", *, check: str | None = "positive",
             default: Any = dataclasses.MISSING) -> Any:
    """A physical quantity stored as an SI float."""
    if kind not in KINDS:
        raise KeyError(kind)
    return dataclasses.field(default=default,
                             metadata={"spec": Spec(doc, kind, symbol, check, "quantity")})


def count(doc: str, symbol: str = "", *, default: Any = dataclasses.MISSING) -> Any:
    """A positive whole number (units in series, in parallel, in the chain)."""
    return dataclasses.field(default=default,
                             metadata={"spec": Spec(doc, None, symbol, "positive", "count")})


def choice(doc: str, choices: tuple[str, ...], *, default: Any = dataclasses.MISSING) -> Any:
    """One word from a fixed list."""
    return dataclasses.field(default=default,
                             metadata={"spec": Spec(doc, None, "", None, "choice", choices)})


def quantities(kind: str, doc: str, symbol: str = "", *, check: str | None = "positive",
               default: Any = dataclasses.MISSING) -> Any:
    """A list of physical quantities of one kind, stored as a tuple of SI floats."""
    if kind not in KINDS:
        raise KeyError(kind)
    return dataclasses.field(default=default,
                             metadata={"spec": Spec(doc, kind, symbol, check, "quantities")})


def number(doc: str, symbol: str = "", *, check: str | None = "nonnegative",
           default: Any = dataclasses.MISSING) -> Any:
    """A dimensionless number (a damping ratio), written without a unit."""
    return dataclasses.field(default=default,
                             metadata={"spec": Spec(doc, None, symbol, check, "number")})


def text(doc: str, *, default: Any = dataclasses.MISSING) -> Any:
    """A string (a compensator expression)."""
    return dataclasses.field(default=default,
                             metadata={"spec": Spec(doc, None, "", None, "text")})


def numbers(doc: str, symbol: str = "", *, check: str | None = "nonnegative",
            default: Any = dataclasses.MISSING, fill: str = "") -> Any:
    """A list of dimensionless numbers (damping ratios of the lowest modes), as a tuple;
    elements past its end stand at the value of the field ``fill`` (see :class:`Spec`)."""
    return dataclasses.field(default=default, metadata={
        "spec": Spec(doc, None, symbol, check, "numbers", fill=fill)})


def part(doc: str, *, default: Any = dataclasses.MISSING) -> Any:
    """A nested design object (a sub-table in the file)."""
    return dataclasses.field(default=default,
                             metadata={"spec": Spec(doc, None, "", None, "part")})


def specs(cls: type) -> dict[str, Spec]:
    """The field specs of a design class, in declaration order."""
    return {f.name: f.metadata["spec"] for f in dataclasses.fields(cls) if "spec" in f.metadata}


def check_fields(obj: object) -> None:
    """Validate every field of ``obj`` against its spec.

    Raises
    ------
    DesignError
        Naming the field, its value and the range expected, e.g.
        ``"theta0 = 95 deg: expected an angle in (0 deg, 90 deg)"``.
    """
    for name, spec in specs(type(obj)).items():
        value = getattr(obj, name)
        if value is None:
            continue
        if spec.role == "count":
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise DesignError(f"{name} = {quote_value(value)}: expected a positive whole "
                                  "number")
            if value > MAX_COUNT:
                raise DesignError(f"{name} = {value}: expected a positive whole number of at "
                                  f"most {MAX_COUNT}")
        elif spec.role == "text":
            if not isinstance(value, str):
                raise DesignError(f"{name} = {quote_value(value)}: expected a string")
        elif spec.role == "choice":
            if value not in spec.choices:
                raise DesignError(f"{name} = {quote_value(value)}: expected one of "
                                  f"{', '.join(map(repr, spec.choices))}")
        elif spec.role == "quantity":
            _check_quantity(name, spec, value)
        elif spec.role == "number":
            _check_number(name, spec, value)
        elif spec.role == "numbers":
            if not isinstance(value, tuple) or not value:
                raise DesignError(f"{name} = {quote_value(value)}: expected a non-empty list")
            for i, item in enumerate(value):
                _check_number(f"{name}[{i}]", spec, item)
        elif spec.role == "quantities":
            if not isinstance(value, tuple) or not value:
                raise DesignError(f"{name} = {quote_value(value)}: expected a non-empty list")
            for i, item in enumerate(value):
                _check_quantity(f"{name}[{i}]", spec, item)


def _check_number(name: str, spec: Spec, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise DesignError(f"{name} = {quote_value(value)}: expected a number without a unit")
    if spec.check is not None and not RANGE_CHECKS[spec.check](value):
        raise DesignError(f"{name} = {value!r}: expected a number {RANGES[spec.check]}")


def _check_quantity(name: str, spec: Spec, value: Any) -> None:
    assert spec.kind is not None
    kind = KINDS[spec.kind]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise DesignError(f"{name} = {quote_value(value)}: expected {kind.name} as a finite "
                          "number in SI")
    shown = format_quantity(float(value), spec.kind, digits=6)
    if spec.check is not None and not RANGE_CHECKS[spec.check](value):
        raise DesignError(f"{name} = {shown}: expected {kind.name} {RANGES[spec.check]}")
