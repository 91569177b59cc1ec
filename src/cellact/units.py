"""Units at the boundary: the kinds of quantity a design file holds.

Inside cellact every number is an SI float. This module is the one place that
knows how a quantity is written in a file (``"12 N/mm"``), which physical
dimension each kind of field must have, and in which unit people read it
(mm, µm, g, deg). Parsing uses pint; nothing else in the package imports it.

pint is imported on the first quantity read or shown, not with this module: the design
modules import this one, and ``cellact --help`` reads no quantity. Each conversion factor
pint computes (a unit text to an SI unit) is remembered in the user's cache folder, so
that a later run that reads and shows the same units needs no pint at all (``cellact
validate`` starts in half the time); the cache is keyed by the pint and cellact versions,
and a missing, unreadable or unwritable cache only means pint is imported again.
"""

from __future__ import annotations

import atexit
import json
import math
import os
import pickle
import re
import sys
import tempfile
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import TYPE_CHECKING

from cellact.errors import DesignError

if TYPE_CHECKING:
    import pint

__all__ = ["Kind", "KINDS", "parse_quantity", "parse_number", "to_display", "format_quantity",
           "format_number", "format_si", "quote_value", "parse_unit"]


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
    "capacitance": Kind("a capacitance", "[capacitance]", "F", "uF"),
    "quadratic_damping": Kind("a quadratic drag coefficient", "[force]*[time]^2/[length]^2",
                              "N*s^2/m^2", "N*s^2/m^2"),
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


# --- the grammar of a quantity --------------------------------------------------------------
#
#   quantity := number [ws] unit | number            (ws: spaces or tabs)
#   number   := [sign] (digits ["." [digits]] | "." digits) [("e" | "E") [sign] digits]
#   unit     := ["1" [ws] "/" [ws]] factor (sep factor)*
#   sep      := [ws] ("*" | "·" | "⋅" | "/") [ws] | ws
#   factor   := name [power] | "(" [ws] name [power] (sep name [power])* [ws] ")" [power]
#   power    := [ws] ("^" | "**") [ws] [sign] digit | superscript   (|power| <= 4)
#   name     := a unit of the registry (letters, µ, μ, Ω, °; digits and "_" after the first)
#
# ``*``, ``·``, a space and ``/`` bind equally, left to right: "N/m*s" and "N/m s" are N·s/m,
# as in pint. The space before the unit may be left out when the unit starts with a name
# ("12N/mm"). Nothing here is evaluated: the number is read by ``float`` and the unit becomes
# a product of registry names with small whole powers, which pint then converts.

#: Longest text read as a quantity, in characters; a longer one is refused before parsing.
MAX_LENGTH = 200
#: Most digits in the number before its exponent (a float has 17 significant digits).
MAX_DIGITS = 40
#: Most digits in the number's exponent (``1e999`` is read, and refused as not finite).
MAX_EXPONENT_DIGITS = 3
#: Largest power of a unit name or of a parenthesized group, in magnitude (``mm^4``).
MAX_POWER = 4
#: Longest unit name, in characters.
MAX_NAME_LENGTH = 40
#: Characters of a refused value quoted in an error message; the rest is cut.
SHOWN_LENGTH = 40

_NUMBER = re.compile(
    r"(?P<sign>[+-]?)(?P<mantissa>[0-9]+(?:\.[0-9]*)?|\.[0-9]+)"
    r"(?:[eE](?P<exponent>[+-]?[0-9]+))?", re.ASCII)
_NAME = re.compile(r"[A-Za-zµμΩ°][A-Za-z0-9_]*")
_POWER = re.compile(r"[ \t]*(?:\^|\*\*)[ \t]*(?P<p>[+-]?[0-9]+)", re.ASCII)
_SUPERSCRIPT = re.compile(r"(?P<p>⁻?[⁰¹²³⁴⁵⁶⁷⁸⁹]+)")
_SEP = re.compile(r"[ \t]*(?P<op>[*·⋅/])[ \t]*|[ \t]+")
_SUPER_DIGITS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
_NOT_FINITE = re.compile(r"[-+−]?(?:nan|inf(?:inity)?)\b", re.IGNORECASE)
_MINUS_SIGNS = "−‐‑‒–—﹣－"


def _skip(text: str, pos: int) -> int:
    """The position after the blanks (spaces and tabs) at ``pos``."""
    while pos < len(text) and text[pos] in " \t":
        pos += 1
    return pos


class _Refused(Exception):
    """A grammar error: why, without the field (``parse_quantity`` adds it)."""


def _char(text: str, at: int) -> str:
    """``'x' at character 3`` (1-based), with a hint for look-alike characters."""
    ch = text[at]
    hint = " (a Unicode dash; write the ASCII '-')" if ch in _MINUS_SIGNS else ""
    return f"{ch!r} at character {at + 1}{hint}"


def _read_power(text: str, pos: int) -> tuple[int, int]:
    """An optional power at ``pos``: (power, position after it); (1, pos) when none."""
    m = _POWER.match(text, pos)
    if m:
        digits = m.group("p")
        at = m.start("p")
    elif m := _SUPERSCRIPT.match(text, pos):
        digits = m.group("p").translate(_SUPER_DIGITS)
        at = m.start("p")
    else:
        if text.startswith(("^", "**"), _skip(text, pos)):
            raise _Refused(f"the power at character {pos + 1} is not a whole number from "
                           f"{-MAX_POWER} to {MAX_POWER}")
        return 1, pos
    if len(digits.lstrip("+-")) > 2 or abs(int(digits)) > MAX_POWER:
        raise _Refused(f"the power {digits[:8]} at character {at + 1} is too large; powers are "
                       f"whole numbers from {-MAX_POWER} to {MAX_POWER}")
    return int(digits), m.end()


@lru_cache(maxsize=512)
def _unit_terms(text: str, offset: int = 0) -> tuple[tuple[str, int], ...]:
    """The unit ``text`` as (name, power) pairs, in the order written; a :class:`_Refused`
    when it does not follow the grammar. ``offset`` shifts the character positions told.

    >>> _unit_terms("g*mm^2")
    (('g', 1), ('mm', 2))
    >>> _unit_terms("N*mm*s/rad")
    (('N', 1), ('mm', 1), ('s', 1), ('rad', -1))
    """
    pad = " " * offset
    text = pad + text
    terms: list[tuple[str, int]] = []
    pos = offset
    sign = 1
    if text.startswith("1", pos):
        after = _skip(text, pos + 1)
        if not text.startswith("/", after):
            raise _Refused(f"a second number at character {pos + 1}; expected one number "
                           "and its unit")
        pos = _skip(text, after + 1)
        sign = -1
    while True:
        if pos >= len(text):
            raise _Refused("the unit ends too soon" if terms or sign < 0 else "no unit")
        if text[pos] == "(":
            inner: list[tuple[str, int]] = []
            pos = _skip(text, pos + 1)
            inner_sign = 1
            while True:
                pos = _name(text, pos, inner, inner_sign)
                sep = _SEP.match(text, pos)
                end = _skip(text, pos)
                if end < len(text) and text[end] == ")":
                    pos = end + 1
                    break
                if not sep or sep.end() >= len(text):
                    raise _Refused(f"the '(' is not closed; expected ')' at character {pos + 1}")
                inner_sign = -1 if sep.group("op") == "/" else 1
                pos = sep.end()
            power, pos = _read_power(text, pos)
            terms += [(name, sign * p * power) for name, p in inner]
        else:
            pos = _name(text, pos, terms, sign)
        if pos >= len(text):
            break
        sep = _SEP.match(text, pos)
        if not sep:
            raise _Refused(f"unexpected {_char(text, pos)}")
        if sep.end() >= len(text):
            raise _Refused("the unit ends too soon")
        sign = -1 if sep.group("op") == "/" else 1
        pos = sep.end()
    return tuple(terms)


def _name(text: str, pos: int, terms: list[tuple[str, int]], sign: int) -> int:
    """Read ``name [power]`` at ``pos`` into ``terms``; the position after it."""
    m = _NAME.match(text, pos)
    if not m:
        if text[pos] == "(":
            raise _Refused(f"parentheses nested at character {pos + 1}; at most one level")
        if text[pos] == ")":
            raise _Refused(f"unexpected ')' at character {pos + 1}")
        if text[pos].isdigit():
            raise _Refused(f"a number at character {pos + 1} inside the unit; expected one "
                           "number and its unit")
        raise _Refused(f"unexpected {_char(text, pos)}")
    if len(m.group()) > MAX_NAME_LENGTH:
        raise _Refused(f"a unit name longer than {MAX_NAME_LENGTH} characters at character "
                       f"{pos + 1}")
    power, end = _read_power(text, m.end())
    terms.append((m.group(), sign * power))
    return end


def _split(text: str) -> tuple[float, str | None, int]:
    """``text`` (stripped, at most :data:`MAX_LENGTH` long) as (number, unit text or None,
    where the unit starts); a :class:`_Refused` when it is not a number and a unit."""
    if not text:
        raise _Refused("it is empty")
    if _NOT_FINITE.match(text):
        raise _NotFinite
    m = _NUMBER.match(text)
    if not m:
        if text[0] in _MINUS_SIGNS:
            raise _Refused(f"it starts with {_char(text, 0)}")
        raise _Refused(f"it does not start with a number; found {_char(text, 0)}")
    mantissa, exponent = m.group("mantissa"), m.group("exponent") or ""
    digits = len(mantissa) - ("." in mantissa)
    if digits > MAX_DIGITS:
        raise _Refused(f"the number has {digits} digits; at most {MAX_DIGITS} are read")
    if len(exponent.lstrip("+-")) > MAX_EXPONENT_DIGITS:
        raise _Refused(f"the exponent {exponent[:12]} has more than {MAX_EXPONENT_DIGITS} "
                       "digits")
    number = float(m.group())
    if math.isinf(number):
        raise _NotFinite
    if (number == 0.0 and mantissa.strip("0.")) or 0.0 < abs(number) < sys.float_info.min:
        raise _Refused("the number is too small to be represented (below 2.2e-308)")
    pos = m.end()
    rest = text[pos:]
    if not rest:
        return number, None, pos
    spaced = _skip(text, pos)
    ch = text[spaced]
    if ch in "*/^+-()" and spaced == pos or ch in "*^+-" and spaced > pos:
        raise _Refused(f"unexpected {_char(text, spaced)}: arithmetic is not evaluated; write "
                       "one number and its unit")
    if ch == "1" and spaced > pos or _NAME.match(ch) or ch == "(" and spaced > pos:
        return number, text[spaced:], spaced
    if ch.isdigit() or ch == ".":
        raise _Refused(f"a second number at character {spaced + 1}; expected one number and "
                       "its unit")
    raise _Refused(f"unexpected {_char(text, spaced)}")


class _NotFinite(Exception):
    """The number is not finite (NaN, inf or beyond the float range)."""


def _shown(raw: object) -> str:
    """``raw`` as quoted in an error: ``repr``, cut to :data:`SHOWN_LENGTH` characters."""
    if isinstance(raw, str):
        text = raw.strip()
        if len(text) > SHOWN_LENGTH:
            return f"{text[:SHOWN_LENGTH]!r}… ({len(raw)} characters)"
        return repr(text)
    if isinstance(raw, int) and not isinstance(raw, bool) and raw.bit_length() > 128:
        return f"<an integer of about {int(raw.bit_length() * math.log10(2)) + 1} digits>"
    try:
        text = repr(raw)
    except Exception:  # a repr that fails (an int past Python's digit limit)
        return f"<a {type(raw).__name__}>"
    return text if len(text) <= SHOWN_LENGTH else f"{text[:SHOWN_LENGTH]}…"


def quote_value(raw: object) -> str:
    """A value as an error message quotes it: its ``repr``, cut to about 40 characters (a
    long string or list, a huge integer are never printed whole).

    >>> quote_value("x" * 100)
    "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx'… (100 characters)"
    """
    return _shown(raw)


# Unit spellings offered as "did you mean" besides the registry's own names and symbols.
_COMMON = ("m", "mm", "um", "µm", "nm", "pm", "cm", "km", "micron", "g", "kg", "mg", "N", "mN",
           "kN", "Pa", "kPa", "MPa", "GPa", "V", "mV", "kV", "J", "mJ", "kJ", "Hz", "kHz", "s",
           "ms", "us", "rad", "mrad", "deg", "degree")


# Spellings that are not names of pint's registry.
_ALIASES = {"°": "degree"}


def _unknown(ureg: pint.UnitRegistry, name: str) -> str:
    """``unknown unit 'x'; did you mean 'y'?`` with the closest names of the registry."""
    import difflib

    names = list(dict.fromkeys((*_COMMON, *ureg)))
    close = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    stem = name.rstrip("0123456789")
    if stem != name and stem and ureg.parse_unit_name(stem):
        hint = f"; for a power write {stem}^{name[len(stem):][:2]}"
    return f"unknown unit {name!r}{hint}"


def _parse_unit(ureg: pint.UnitRegistry, text: str, offset: int = 0) -> pint.Unit:
    """The pint unit of a unit text that follows the grammar; a :class:`_Refused` otherwise
    (an unknown name, with the closest names of the registry)."""
    import pint

    powers: dict[str, int] = {}
    for name, p in _unit_terms(text, offset):
        name = _ALIASES.get(name, name)
        if not ureg.parse_unit_name(name):
            raise _Refused(_unknown(ureg, name))
        powers[name] = powers.get(name, 0) + p
    canonical = " * ".join(f"{n} ** {p}" for n, p in powers.items() if p)
    if not canonical:
        raise _Refused("the unit cancels out")
    try:
        return ureg.parse_units(canonical)
    except (pint.PintError, ArithmeticError, ValueError, TypeError) as exc:
        raise _Refused(str(exc).splitlines()[0] if str(exc) else type(exc).__name__) from None


class _WrongDimension(Exception):
    """The unit has another dimension than the one asked for."""


@cache
def _conversions() -> dict[str, float]:
    """Conversion factors remembered from earlier runs: ``"unit|si" -> factor``."""
    try:
        with open(_conversions_path(), encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return {}
    ok = isinstance(data, dict) and all(isinstance(v, float) for v in data.values())
    return data if ok else {}


@cache
def _conversions_path() -> str:
    from importlib.metadata import version

    import platformdirs

    from cellact import __version__

    folder = platformdirs.user_cache_path("cellact", appauthor=False)
    return str(folder / f"conversions-pint{version('pint')}-cellact{__version__}.json")


_NEW_CONVERSIONS: dict[str, float] = {}


def _save_conversions() -> None:
    """Write the conversions learnt in this run (atomically; any failure is silent)."""
    if not _NEW_CONVERSIONS:
        return
    path = _conversions_path()
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        data = {**_conversions(), **_NEW_CONVERSIONS}
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f)
        os.replace(tmp, path)
    except OSError:
        pass


atexit.register(_save_conversions)


def _conversion(unit: str, si: str, offset: int = 0) -> float:
    """The factor f such that ``number unit`` is ``number * f`` in ``si``.

    From the conversion cache when this unit text was converted before, else by pint (and
    then remembered); the same product either way, so a run gives the same floats whether
    pint was imported or not. Raises :class:`_Refused` (not a unit of the registry) or
    :class:`_WrongDimension`.
    """
    key = f"{unit}|{si}"
    known = _conversions().get(key, _NEW_CONVERSIONS.get(key))
    if known is not None:
        return known
    ureg = _registry()
    units = _parse_unit(ureg, unit, offset)
    target = _unit(ureg, si)
    if units.dimensionality != target.dimensionality:
        raise _WrongDimension
    factor = float(ureg.Quantity(1.0, units).to(si).magnitude)
    if math.isfinite(factor) and factor > 0:
        _NEW_CONVERSIONS[key] = factor
    return factor


def _unit(ureg: pint.UnitRegistry, unit: str) -> pint.Quantity:
    """One of this module's own units (``KINDS``' ``si`` and ``display``) as a quantity."""
    return ureg.Quantity(1.0, _parse_unit(ureg, unit))


def parse_quantity(raw: object, kind: str, field: str) -> float:
    """Parse a value with its unit into an SI float.

    The text follows the grammar at the top of this section (also in ``docs/design-file.md``,
    "How values are written"): one number, then a unit made of the registry's unit names.
    Nothing is evaluated, so the time taken is bounded by :data:`MAX_LENGTH`.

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
        The value in the kind's SI unit: finite, and zero or at least the smallest normal
        float in magnitude.

    Raises
    ------
    DesignError
        When the value is not a string with a unit of the right dimension, does not follow
        the grammar, is longer than :data:`MAX_LENGTH`, or is not finite.
    """
    k = KINDS[kind]
    example = f'"{_example(kind)}"'
    if isinstance(raw, bool) or not isinstance(raw, (str, int, float)):
        raise DesignError(
            f"{field} = {_shown(raw)}: expected {k.name} ({k.dimension}) as a string with its "
            f"unit, e.g. {example}"
        )
    if not isinstance(raw, str):
        raise DesignError(
            f"{field} = {_shown(raw)}: expected {k.name} with its unit, as a string, "
            f"e.g. {example}"
        )

    def refuse(reason: str) -> DesignError:
        return DesignError(f"{field} = {_shown(raw)}: cannot read it as a quantity ({reason}); "
                           f"expected {k.name} such as {example}")

    if len(raw) > MAX_LENGTH:
        raise refuse(f"longer than {MAX_LENGTH} characters")
    text = raw.strip()
    shown = text.replace("\t", " ")  # unquoted, in the messages past the grammar
    if len(shown) > SHOWN_LENGTH:
        shown = f"{shown[:SHOWN_LENGTH]}… ({len(raw)} characters)"
    try:
        number, unit, offset = _split(text)
        if unit is None:
            raise DesignError(
                f"{field} = {shown}: the unit is missing; expected {k.name} ({k.dimension}), "
                f"e.g. {example}"
            )
        _unit_terms(unit, offset)  # the grammar first: a bad text never imports pint
        value = number * _conversion(unit, k.si, offset)
    except _Refused as exc:
        raise refuse(str(exc)) from None
    except _NotFinite:
        raise DesignError(f"{field} = {_shown(raw)}: expected a finite value, e.g. {example}"
                          ) from None
    except _WrongDimension:
        raise DesignError(f"{field} = {shown}: expected {k.name} ({k.dimension})") from None
    if not math.isfinite(value):
        raise DesignError(f"{field} = {shown}: expected a finite value (it is {value} "
                          f"{k.si}), e.g. {example}")
    if number != 0.0 and abs(value) < sys.float_info.min:  # underflows in SI
        raise DesignError(f"{field} = {shown}: too small to be represented in {k.si} "
                          f"(below 2.2e-308)")
    return value


def parse_unit(raw: object, kind: str, field: str) -> float:
    """The SI factor of a unit written alone (a data file's ``"um"``, ``"N/mm"``), read by the
    unit rule of the quantity grammar: ``value_in_si = number * factor``.

    >>> parse_unit("mm", "length", "displacement unit")
    0.001

    Raises
    ------
    DesignError
        When ``raw`` is not a unit of the grammar, or of another dimension than ``kind``'s.
    """
    k = KINDS[kind]
    if not isinstance(raw, str):
        raise DesignError(f"{field} = {_shown(raw)}: expected a unit of {k.name} as text, "
                          f"e.g. '{k.display}'")
    text = raw.strip()
    try:
        if len(text) > MAX_LENGTH:
            raise _Refused(f"longer than {MAX_LENGTH} characters")
        if not text:
            raise _Refused("it is empty")
        _unit_terms(text)  # the grammar first: a bad text never imports pint
        factor = _conversion(text, k.si)
    except _Refused as exc:
        raise DesignError(f"{field} = {_shown(raw)}: cannot read it as a unit ({exc}); "
                          f"expected a unit of {k.name} such as '{k.display}'") from None
    except _WrongDimension:
        raise DesignError(f"{field} = {_shown(raw)}: expected a unit of {k.name} "
                          f"({k.dimension}), such as '{k.display}'") from None
    if not (math.isfinite(factor) and factor > 0):
        raise DesignError(f"{field} = {_shown(raw)}: a unit without a finite, positive factor "
                          f"to {k.si}")
    return factor


def parse_number(raw: object, field: str) -> float:
    """A plain number without a unit (a count, a ratio, a percentage), read by the number
    rule of the quantity grammar: finite, ASCII digits, no expression.

    >>> parse_number(" 12.5e-1 ", "--vary chain.units start")
    1.25
    """
    text = str(raw).strip()
    try:
        if len(text) > MAX_LENGTH:
            raise _Refused(f"it is longer than {MAX_LENGTH} characters")
        number, unit, _ = _split(text)
    except _NotFinite:
        raise DesignError(f"{field} = {_shown(raw)}: expected a finite number") from None
    except _Refused as exc:
        raise DesignError(f"{field} = {_shown(raw)}: {exc}; expected a plain number such as "
                          "2.5") from None
    if unit is not None:
        raise DesignError(f"{field} = {_shown(raw)}: expected a number without a unit")
    return number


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
    return _conversion(unit, si)


def to_display(value: float, kind: str, unit: str | None = None) -> float:
    """Convert an SI value to the kind's display unit (or ``unit``)."""
    k = KINDS[kind]
    return value / _factor(unit or k.display, k.si)


def format_quantity(value: float | None, kind: str, digits: int = 4,
                    unit: str | None = None, *, prefix: bool = False) -> str:
    """Format an SI value in the unit people read, e.g. ``'12 N/mm'``.

    With ``prefix``, the number is written by :func:`format_number`: ``digits``
    significant digits, never in e-notation, the display unit's SI prefix moved when the
    number reads badly in it (``3415 µm`` reads ``3.415 mm``, ``3.833e+04 N/mm`` reads
    ``38.33 kN/mm``). Without it (error messages), ``%g`` in the display unit.
    """
    if value is None:
        return "—"
    k = KINDS[kind]
    shown = to_display(value, kind, unit)
    if prefix:
        return format_number(shown, digits, unit or k.display)
    return f"{shown:.{digits}g} {_pretty(unit or k.display)}"


#: SI prefixes by power of ten, and the units that take one.
_PREFIXES = {-12: "p", -9: "n", -6: "u", -3: "m", 0: "", 3: "k", 6: "M", 9: "G"}
_PREFIXED_UNITS = ("Pa", "Hz", "m", "g", "N", "J", "V", "s", "W", "A", "F")
_TO_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _split_prefix(unit: str) -> tuple[int, str, str] | None:
    """``"N/mm"`` as (0, "N", "/mm"), ``"kJ/m^3"`` as (3, "J", "/m^3"); ``None`` when the
    first factor of ``unit`` takes no SI prefix (``deg``, ``1/s``, ``mm^3``)."""
    match = re.match(r"([A-Za-zµ]+)(.*)", unit)
    if match is None or match.group(2).startswith("^"):
        return None
    head, rest = match.groups()
    head = head.replace("µ", "u")
    for base in _PREFIXED_UNITS:
        if head == base:
            return 0, base, rest
        if head.endswith(base) and len(head) == len(base) + 1:
            power = {v: k for k, v in _PREFIXES.items() if v}.get(head[0])
            if power is not None:
                return power, base, rest
    return None


def _shown_prefix(power: int) -> str:
    return _PREFIXES[power].replace("u", "µ")


def _plain(value: float, digits: int) -> str:
    """``value`` to ``digits`` significant digits in fixed notation, trailing zeros cut."""
    if value == 0:
        return "0"
    exponent = math.floor(math.log10(abs(value)))
    decimals = digits - 1 - exponent
    rounded = round(value, decimals)
    text = f"{rounded:.{max(decimals, 0)}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def format_number(value: float | None, digits: int = 4, unit: str = "") -> str:
    """A number as the report and the tables show every number: ``digits`` significant
    digits, never in e-notation, with ``unit`` (given in this module's spelling, ``um``,
    ``N*mm/rad``, ``m^3``).

    When ``unit`` takes an SI prefix and the number reads badly in it (outside [0.1, 1000),
    or [0.01, 10000) for a compound unit), the prefix is moved so that the number lies in
    [1, 1000) (``format_number(3415, 4, "um")`` is ``"3.415 mm"``); otherwise the number
    is written in full between 10⁻³ and 10⁶ and as ``m×10ⁿ`` outside. ``None`` and NaN
    are a dash; infinities ``∞``.
    """
    if value is None or math.isnan(value):
        return "—"
    tail = f" {_pretty(unit)}" if unit and unit not in ("%", "°") else unit
    tail = " %" if unit == "%" else tail
    if math.isinf(value):
        return ("∞" if value > 0 else "-∞") + tail
    split = _split_prefix(unit) if unit and value != 0 else None
    if split is not None:
        power, base, rest = split
        mantissa = float(f"{value:.{digits - 1}e}")  # rounded first: 999.96 is 1000
        # the display unit stays while the number reads well in it: [0.1, 1000) for a
        # plain unit (0.345 g, 480 µm), [0.01, 10000) for a compound one (0.011 N/mm)
        low, high = (0.01, 1e4) if rest else (0.1, 1e3)
        if rest == "/mm" and abs(mantissa) < 0.1:  # 0.011 N/mm reads 11 N/m
            return format_number(value * 1e3, digits, _PREFIXES[power] + base + "/m")
        if low <= abs(mantissa) < high:
            return f"{_plain(value, digits)} {_pretty(unit)}"
        shift = 3 * math.floor(math.log10(abs(mantissa)) / 3)
        total = min(max(power + shift, min(_PREFIXES)), max(_PREFIXES))
        if base == "g" and total > 3:  # no Mg: kilograms
            total = 3
        scaled = mantissa / 10.0 ** (total - power)
        if 1e-3 <= abs(scaled) < 1e6:
            return f"{_plain(scaled, digits)} {_shown_prefix(total)}{base}{_pretty(rest)}"
        value, tail = scaled, f" {_shown_prefix(total)}{base}{_pretty(rest)}"
    if value == 0 or 1e-3 <= abs(value) < 1e6:
        return _plain(value, digits) + tail
    mantissa_text, exp = f"{value:.{digits - 1}e}".split("e")
    mantissa_text = mantissa_text.rstrip("0").rstrip(".") if "." in mantissa_text else \
        mantissa_text
    return f"{mantissa_text}×10{str(int(exp)).translate(_TO_SUPERSCRIPT)}{tail}"


def _pretty(unit: str) -> str:
    """``um`` → ``µm``, ``uF`` → ``µF`` (the micro of any prefixed unit), ``^2`` → ``²``..."""
    micro = re.sub(r"\bu(?=(?:" + "|".join(_PREFIXED_UNITS) + r")\b)", "µ", unit)
    return micro.replace("^2", "²").replace("^3", "³").replace("*", "·")


def format_si(value: float, kind: str) -> str:
    """Write an SI value as a file string that reads back to the same float.

    The display unit is used when the value survives the round trip through
    it exactly; otherwise the SI unit, with ``repr`` precision.
    """
    k = KINDS[kind]
    factor = _factor(k.display, k.si)
    shown = value / factor
    text = f"{shown!r} {k.display}"
    try:
        if math.isfinite(shown) and parse_quantity(text, kind, "round trip") == value:
            return _trim(text)
    except DesignError:  # e.g. a value too large for the display unit: SI is exact
        pass
    return f"{value!r} {k.si}"


def _trim(text: str) -> str:
    number, unit = text.split(" ", 1)
    if number.endswith(".0"):
        number = number[:-2]
    return f"{number} {unit}"
