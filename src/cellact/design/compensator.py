"""Compensators written as rational expressions in s, parsed without ``eval``.

Grammar (numbers, ``s``, ``+ - * /``, ``^`` or ``**`` with an integer exponent, parentheses)::

    expr   := term (("+" | "-") term)*
    term   := factor (("*" | "/") factor)*
    factor := ("+" | "-")* power
    power  := atom (("^" | "**") ["+" | "-"] integer)?
    atom   := number | "s" | "(" expr ")"
    number := digits ["." [digits]] [exponent] | "." digits [exponent]   (ASCII digits)

The value is a ratio of two polynomials in s (numpy coefficient arrays, highest power
first), e.g. the paper's ``(30*s + 1)/s^4 * 1e9/(0.006*s + 1)^3`` (eqs. 17-19).

The parser is bounded: the text, its tokens, the nesting of parentheses, the exponents
and the degree of every intermediate polynomial have limits (the module constants below),
each checked before the work it bounds, so any text is read or refused in well under a
millisecond per character. Every number must be finite and normal (not ``1e-320``); the
result must be finite, non-zero and proper.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cellact.errors import DesignError

__all__ = ["Rational", "parse_compensator", "PAPER_COMPENSATOR", "MAX_LENGTH", "MAX_TOKENS",
           "MAX_DEPTH", "MAX_EXPONENT", "MAX_DEGREE"]

#: Eqs. (17)-(19): G_c = G_lf G_hf.
PAPER_COMPENSATOR = "(30*s + 1)/s^4 * 1e9/(0.006*s + 1)^3"

#: Longest compensator text, in characters (the paper's is 36).
MAX_LENGTH = 1000
#: Most tokens (numbers, ``s``, operators, parentheses) in one compensator.
MAX_TOKENS = 400
#: Deepest nesting of parentheses.
MAX_DEPTH = 32
#: Largest exponent after ``^`` or ``**``, in magnitude.
MAX_EXPONENT = 12
#: Highest degree of the numerator or denominator, of the result and of every step to it.
MAX_DEGREE = 24
#: Most digits in a number before its exponent (a float has 17 significant digits).
MAX_DIGITS = 40
#: Characters of a refused text quoted in an error message; the rest is cut.
SHOWN_LENGTH = 60

_NUMBER = r"[0-9]+\.?[0-9]*(?:[eE][+-]?[0-9]+)?|\.[0-9]+(?:[eE][+-]?[0-9]+)?"
_TOKEN = re.compile(rf"\s*(?:({_NUMBER})|(\*\*|[-+*/^()])|(s)|(\S))")
_NOT_FINITE = re.compile(r"(?:nan|inf(?:inity)?)", re.IGNORECASE)
_TINY = sys.float_info.min


@dataclass(frozen=True)
class Rational:
    """num(s) / den(s), coefficients highest power first."""

    num: NDArray[Any]
    den: NDArray[Any]

    def __add__(self, o: Rational) -> Rational:
        return Rational(np.polyadd(np.polymul(self.num, o.den), np.polymul(o.num, self.den)),
                        np.polymul(self.den, o.den))

    def __neg__(self) -> Rational:
        return Rational(-self.num, self.den)

    def __sub__(self, o: Rational) -> Rational:
        return self + (-o)

    def __mul__(self, o: Rational) -> Rational:
        return Rational(np.polymul(self.num, o.num), np.polymul(self.den, o.den))

    def __truediv__(self, o: Rational) -> Rational:
        if not np.any(o.num):
            raise ZeroDivisionError
        return Rational(np.polymul(self.num, o.den), np.polymul(self.den, o.num))

    def __pow__(self, k: int) -> Rational:
        base = self if k >= 0 else Rational(self.den, self.num)
        out = Rational(np.array([1.0]), np.array([1.0]))
        for _ in range(abs(k)):
            out = out * base
        return out

    @property
    def degree(self) -> int:
        """The higher degree of numerator and denominator, as stored (zeros not trimmed)."""
        return max(len(self.num), len(self.den)) - 1

    def normalized(self) -> Rational:
        """Leading zeros trimmed and the denominator made monic."""
        num, den = np.trim_zeros(self.num, "f"), np.trim_zeros(self.den, "f")
        if len(num) == 0:
            num = np.array([0.0])
        return Rational(num / den[0], den / den[0])

    def __call__(self, s: complex | NDArray[np.complex128]) -> NDArray[np.complex128]:
        return np.polyval(self.num, s) / np.polyval(self.den, s)


def _shown(text: str) -> str:
    """``text`` quoted for an error message, cut to :data:`SHOWN_LENGTH` characters."""
    if len(text) <= SHOWN_LENGTH:
        return repr(text)
    return f"{text[:SHOWN_LENGTH]!r}… ({len(text)} characters)"


def _refuse(text: str, what: str) -> DesignError:
    return DesignError(f"compensator {_shown(text)}: {what}; expected a rational expression in "
                       "s such as \"(30*s + 1)/s^4\"")


def _degree_of(num: int, den: int) -> int:
    return max(num, den) - 1


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens: list[tuple[str, str, int]] = []
        self.depth = 0
        pos = 0
        while pos < len(text):
            m = _TOKEN.match(text, pos)
            if m is None:  # only blanks are left
                break
            if m.group(4):
                at = m.start(4)
                word = _NOT_FINITE.match(text, at)
                if word:
                    self._fail(f"{word.group()!r}", at, "is not a finite number")
                self._fail(f"unexpected {m.group(4)!r}", at)
            group = 1 if m.group(1) else 2 if m.group(2) else 3
            self.tokens.append((("num", "op", "s")[group - 1], m.group(group), m.start(group)))
            if len(self.tokens) > MAX_TOKENS:
                raise _refuse(text, f"more than {MAX_TOKENS} tokens")
            pos = m.end()
        self.i = 0

    def _fail(self, what: str, at: int, why: str = "") -> None:
        raise _refuse(self.text, f"{what} at character {at + 1}" + (f" {why}" if why else ""))

    def peek(self) -> tuple[str, str, int] | None:
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def take(self, value: str | None = None) -> tuple[str, str, int]:
        tok = self.peek()
        if tok is None:
            self._fail("the expression ends too soon", len(self.text))
        assert tok is not None
        if value is not None and tok[1] != value:
            self._fail(f"expected {value!r}, found {tok[1]!r}", tok[2])
        self.i += 1
        return tok

    def _bounded(self, value: Rational, at: int) -> Rational:
        """``value``, once its degree is within :data:`MAX_DEGREE`."""
        if value.degree > MAX_DEGREE:
            self._fail(f"the degree reaches {value.degree}", at, f"(at most {MAX_DEGREE})")
        return value

    def _check_degree(self, num: int, den: int, at: int) -> None:
        """Refuse before computing a result whose coefficient arrays would be this long."""
        if _degree_of(num, den) > MAX_DEGREE:
            self._fail(f"the degree would reach {_degree_of(num, den)}", at,
                       f"(at most {MAX_DEGREE})")

    def parse(self) -> Rational:
        if not self.tokens:
            raise _refuse(self.text, "the expression is empty")
        value = self.expr()
        tok = self.peek()
        if tok is not None:
            self._fail(f"unexpected {tok[1]!r}", tok[2])
        return value

    def expr(self) -> Rational:
        value = self.term()
        while (tok := self.peek()) is not None and tok[1] in ("+", "-") and tok[0] == "op":
            self.take()
            rhs = self.term()
            self._check_degree(len(value.num) + len(rhs.den) - 1,
                               len(value.den) + len(rhs.den) - 1, tok[2])
            self._check_degree(len(rhs.num) + len(value.den) - 1, 1, tok[2])
            value = value + rhs if tok[1] == "+" else value - rhs
        return value

    def term(self) -> Rational:
        value = self.factor()
        while (tok := self.peek()) is not None and tok[1] in ("*", "/"):
            self.take()
            rhs = self.factor()
            if tok[1] == "*":
                self._check_degree(len(value.num) + len(rhs.num) - 1,
                                   len(value.den) + len(rhs.den) - 1, tok[2])
                value = value * rhs
            else:
                self._check_degree(len(value.num) + len(rhs.den) - 1,
                                   len(value.den) + len(rhs.num) - 1, tok[2])
                try:
                    value = value / rhs
                except ZeroDivisionError:
                    self._fail("division by zero", tok[2])
        return value

    def factor(self) -> Rational:
        negative = False
        while (tok := self.peek()) is not None and tok[1] in ("+", "-") and tok[0] == "op":
            self.take()
            negative ^= tok[1] == "-"
        value = self.power()
        return -value if negative else value

    def power(self) -> Rational:
        base = self.atom()
        tok = self.peek()
        if tok is not None and tok[1] in ("^", "**"):
            self.take()
            sign = 1
            nxt = self.peek()
            if nxt is not None and nxt[1] in ("-", "+") and nxt[0] == "op":
                self.take()
                sign = -1 if nxt[1] == "-" else 1
            exp = self.take()
            if exp[0] != "num" or not re.fullmatch(r"[0-9]+", exp[1]):
                self._fail(f"the exponent must be a whole number, not {exp[1]!r}", exp[2])
            if len(exp[1].lstrip("0")) > 3 or int(exp[1]) > MAX_EXPONENT:
                self._fail(f"the exponent {exp[1][:12]}", exp[2],
                           f"is too large (at most {MAX_EXPONENT})")
            k = sign * int(exp[1])
            if k < 0 and not np.any(base.num):
                self._fail("zero to a negative power", exp[2])
            if base.degree * abs(k) > MAX_DEGREE:
                self._fail(f"the degree would reach {base.degree * abs(k)}", exp[2],
                           f"(at most {MAX_DEGREE})")
            return self._bounded(base**k, exp[2])
        return base

    def atom(self) -> Rational:
        tok = self.take()
        if tok[0] == "num":
            return Rational(np.array([self._number(tok)]), np.array([1.0]))
        if tok[0] == "s":
            return Rational(np.array([1.0, 0.0]), np.array([1.0]))
        if tok[1] == "(":
            self.depth += 1
            if self.depth > MAX_DEPTH:
                self._fail("a parenthesis", tok[2], f"nested more than {MAX_DEPTH} deep")
            value = self.expr()
            self.take(")")
            self.depth -= 1
            return value
        self._fail(f"unexpected {tok[1]!r}", tok[2])
        raise AssertionError

    def _number(self, tok: tuple[str, str, int]) -> float:
        mantissa, _, exponent = tok[1].lower().partition("e")
        digits = len(mantissa) - ("." in mantissa)
        if digits > MAX_DIGITS:
            self._fail(f"a number of {digits} digits", tok[2], f"(at most {MAX_DIGITS})")
        if len(exponent.lstrip("+-")) > 3:
            self._fail(f"the number {tok[1][:20]!r}", tok[2], "is out of the float range")
        value = float(tok[1])
        if not np.isfinite(value):
            self._fail(f"the number {tok[1]!r}", tok[2], "is not finite (beyond 1.8e308)")
        if value == 0.0 and mantissa.strip("0.") or 0.0 < value < _TINY:
            self._fail(f"the number {tok[1]!r}", tok[2],
                       "is too small to be represented exactly (below 2.2e-308)")
        return value


def parse_compensator(text: str) -> Rational:
    """A compensator C(s) from text.

    Parameters
    ----------
    text : str
        A rational expression in s (the grammar in the module docstring), at most
        :data:`MAX_LENGTH` characters.

    Returns
    -------
    Rational
        C(s) with its denominator monic: finite coefficients, not zero, proper, of degree
        at most :data:`MAX_DEGREE`.

    Raises
    ------
    DesignError
        A one-line message for a malformed text, one past a limit, a number that is not
        finite or too small, a zero compensator, a zero denominator or an improper one.
    """
    if not isinstance(text, str):
        raise DesignError(f"compensator = {text!r:.{SHOWN_LENGTH}}: expected a string, a "
                          "rational expression in s such as \"(30*s + 1)/s^4\"")
    if len(text) > MAX_LENGTH:
        raise _refuse(text, f"longer than {MAX_LENGTH} characters")
    if not text.strip():
        raise _refuse(text, "the expression is empty")
    with np.errstate(all="ignore"):  # an overflow is found below, in the coefficients
        raw = _Parser(text).parse()
        if not np.any(raw.den):
            raise _refuse(text, "the denominator is zero")
        value = raw.normalized()
    coefficients = np.concatenate([value.num, value.den])
    if not np.all(np.isfinite(coefficients)):
        raise _refuse(text, "the coefficients are not finite (beyond 1.8e308)")
    nonzero = coefficients[coefficients != 0]
    if np.any(np.abs(nonzero) < _TINY):
        raise _refuse(text, "a coefficient is too small to be represented exactly "
                      "(below 2.2e-308)")
    if not np.any(value.num):
        raise _refuse(text, "the compensator is zero")
    if len(value.num) > len(value.den):
        raise DesignError(f"compensator {_shown(text)}: improper (more zeros than poles); add "
                          "roll-off poles")
    return value
