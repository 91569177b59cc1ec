"""Units at the boundary: the kinds of quantity a design file holds.

Inside cellact every number is an SI float. This module is the one place that
knows how a quantity is written in a file (``"12 N/mm"``), which physical
dimension each kind of field must have, and in which unit people read it
(mm, µm, g, deg). Parsing uses pint; nothing else in the package imports it.

pint is imported on the first quantity read or shown, not with this module: the design
modules import this one, and ``cellact --help`` reads no quantity.
"""

from __future__ import annotations

import math
import pickle
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, Any

from cellact.errors import DesignError

if TYPE_CHECKING:
    import pint

__all__ = ["Kind", "KINDS", "parse_quantity", "to_display", "format_quantity", "format_si"]


@dataclass(frozen=True)
class Kind:
    """A kind of physical quantity.

    Parameters
    ----------
    name : str
        What the quantity is, as said in an error ("a stiffness").
    dimension : str
        The dimension as people write it ("[force]/[length]").
    si : str
        The SI unit the value is stored in.
    display : str
        The unit the value is shown in.
    """

    name: str
    dimension: str
    si: str
    display: str


KINDS: dict[str, Kind] = {
    "length": Kind("a length", "[length]", "m", "mm"),
    "small_length": Kind("a length", "[length]", "m", "um"),
    "mass": Kind("a mass", "[mass]", "kg", "g"),
    "angle": Kind("an angle", "[angle]", "rad", "deg"),
    "force": Kind("a force", "[force]", "N", "N"),
    "stiffness": Kind("a stiffness", "[force]/[length]", "N/m", "N/mm"),
    "torsional_stiffness": Kind(
        "a torsional stiffness", "[force]*[length]/[angle]", "N*m/rad", "N*mm/rad"
    ),
    "inertia": Kind("a moment of inertia", "[mass]*[length]^2", "kg*m^2", "g*mm^2"),
    "modulus": Kind("an elastic modulus", "[pressure]", "Pa", "GPa"),
    "stress": Kind("a stress", "[pressure]", "Pa", "MPa"),
    "voltage": Kind("a voltage", "[electric potential]", "V", "V"),
    "piezo_coefficient": Kind("a piezoelectric coefficient", "[length]/[voltage]", "m/V", "pm/V"),
    "force_per_volt": Kind("a force per volt", "[force]/[voltage]", "N/V", "N/V"),
    "energy": Kind("an energy", "[energy]", "J", "mJ"),
    "energy_density": Kind("an energy density", "[energy]/[volume]", "J/m^3", "kJ/m^3"),
    "specific_energy": Kind("an energy per mass", "[energy]/[mass]", "J/kg", "J/kg"),
    "volume": Kind("a volume", "[volume]", "m^3", "mm^3"),
    "frequency": Kind("a frequency", "[frequency]", "Hz", "Hz"),
    "time": Kind("a time", "[time]", "s", "s"),
    "rate": Kind("a rate", "1/[time]", "1/s", "1/s"),
    "damping": Kind("a viscous damping", "[force]*[time]/[length]", "N*s/m", "N*s/m"),
    "rotational_damping": Kind("a rotational damping", "[force]*[length]*[time]/[angle]",
                               "N*m*s/rad", "N*mm*s/rad"),
    "displacement_per_volt": Kind("a displacement per volt", "[length]/[voltage]", "m/V",
                                  "nm/V"),
}


@cache
def _registry() -> pint.UnitRegistry:
    import pint

    ureg: pint.UnitRegistry
    try:
        # pint keeps its parsed definition files in the user's cache folder (":auto:", e.g.
        # ~/.cache/pint), which makes a registry ~10x faster to build after the first run.
        ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except (OSError, EOFError, pickle.UnpicklingError):
        # No usable cache (a folder that cannot be created or written, or a cache file cut
        # short, as another process writes it): build the registry from pint's files instead.
        ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    ureg.define("micron = micrometer = µm")
    return ureg


def _unit(ureg: pint.UnitRegistry, unit: str) -> pint.Quantity:
    return ureg.Quantity(1.0, unit)


def parse_quantity(raw: object, kind: str, field: str) -> float:
    """Parse a value with its unit into an SI float.

    Parameters
    ----------
    raw : object
        The value as found in the file: a string such as ``"12 N/mm"``.
    kind : str
        A key of :data:`KINDS`: the dimension the value must have.
    field : str
        The dotted key path, for the error message.

    Returns
    -------
    float
        The value in the kind's SI unit.

    Raises
    ------
    DesignError
        When the value is not a string with a unit of the right dimension.
    """
    k = KINDS[kind]
    example = f'"{_example(kind)}"'
    if isinstance(raw, bool) or not isinstance(raw, (str, int, float)):
        raise DesignError(
            f"{field} = {raw!r}: expected {k.name} ({k.dimension}) as a string with its unit, "
            f"e.g. {example}"
        )
    if not isinstance(raw, str):
        raise DesignError(
            f"{field} = {raw!r}: expected {k.name} with its unit, as a string, e.g. {example}"
        )
    import pint

    ureg = _registry()
    try:
        q: Any = ureg.Quantity(raw.strip())
    except (pint.PintError, ValueError, TypeError, AttributeError, SyntaxError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise DesignError(
            f"{field} = {raw!r}: cannot read it as a quantity ({reason}); "
            f"expected {k.name} such as {example}"
        ) from None
    if not isinstance(q, pint.Quantity):
        q = ureg.Quantity(q)
    if q.unitless:
        raise DesignError(
            f"{field} = {raw}: the unit is missing; expected {k.name} ({k.dimension}), "
            f"e.g. {example}"
        )
    target = _unit(ureg, k.si)
    if q.dimensionality != target.dimensionality:
        raise DesignError(f"{field} = {raw}: expected {k.name} ({k.dimension})")
    value = float(q.to(k.si).magnitude)
    if not math.isfinite(value):
        raise DesignError(f"{field} = {raw}: expected a finite value")
    return value


def _example(kind: str) -> str:
    return {
        "length": "12.9 mm",
        "small_length": "80 um",
        "mass": "0.345 g",
        "angle": "8 deg",
        "force": "460 N",
        "stiffness": "12 N/mm",
        "torsional_stiffness": "13 N*mm/rad",
        "inertia": "4.3 g*mm^2",
        "modulus": "110 GPa",
        "stress": "400 MPa",
        "voltage": "150 V",
        "piezo_coefficient": "650 pm/V",
        "force_per_volt": "0.062 N/V",
        "time": "1e-5 s",
        "rate": "2 1/s",
        "damping": "0.5 N*s/m",
        "rotational_damping": "0.01 N*mm*s/rad",
    }.get(kind, "1 " + KINDS[kind].si)


def _factor(unit: str, si: str) -> float:
    ureg = _registry()
    return float(_unit(ureg, unit).to(si).magnitude)


def to_display(value: float, kind: str, unit: str | None = None) -> float:
    """Convert an SI value to the kind's display unit (or ``unit``)."""
    k = KINDS[kind]
    return value / _factor(unit or k.display, k.si)


def format_quantity(value: float | None, kind: str, digits: int = 4,
                    unit: str | None = None) -> str:
    """Format an SI value in the unit people read, e.g. ``'12 N/mm'``."""
    if value is None:
        return "—"
    k = KINDS[kind]
    shown = to_display(value, kind, unit)
    return f"{shown:.{digits}g} {_pretty(unit or k.display)}"


def _pretty(unit: str) -> str:
    return unit.replace("um", "µm").replace("^2", "²").replace("^3", "³").replace("*", "·")


def format_si(value: float, kind: str) -> str:
    """Write an SI value as a file string that reads back to the same float.

    The display unit is used when the value survives the round trip through
    it exactly; otherwise the SI unit, with ``repr`` precision.
    """
    k = KINDS[kind]
    factor = _factor(k.display, k.si)
    shown = value / factor
    text = f"{shown!r} {k.display}"
    if parse_quantity(text, kind, "round trip") == value:
        return _trim(text)
    return f"{value!r} {k.si}"


def _trim(text: str) -> str:
    number, unit = text.split(" ", 1)
    if number.endswith(".0"):
        number = number[:-2]
    return f"{number} {unit}"
