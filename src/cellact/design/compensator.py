"""Compensators written as rational expressions in s, parsed without ``eval``.

Grammar (numbers, ``s``, ``+ - * /``, ``^`` or ``**`` with an integer exponent, parentheses)::

    expr   := term (("+" | "-") term)*
    term   := factor (("*" | "/") factor)*
    factor := ("+" | "-") factor | power
    power  := atom (("^" | "**") integer)?
    atom   := number | "s" | "(" expr ")"

The value is a ratio of two polynomials in s (numpy coefficient arrays, highest power
first), e.g. the paper's ``(30*s + 1)/s^4 * 1e9/(0.006*s + 1)^3`` (eqs. 17-19).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cellact.errors import DesignError

__all__ = ["Rational", "parse_compensator", "PAPER_COMPENSATOR"]

#: Eqs. (17)-(19): G_c = G_lf G_hf.
PAPER_COMPENSATOR = "(30*s + 1)/s^4 * 1e9/(0.006*s + 1)^3"

_NUMBER = r"\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?"
_TOKEN = re.compile(rf"\s*(?:({_NUMBER})|(\*\*|[-+*/^()])|(s)|(\S))")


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

    def normalized(self) -> Rational:
        """Leading zeros trimmed and the denominator made monic."""
        num, den = np.trim_zeros(self.num, "f"), np.trim_zeros(self.den, "f")
        if len(num) == 0:
            num = np.array([0.0])
        return Rational(num / den[0], den / den[0])

    def __call__(self, s: complex | NDArray[np.complex128]) -> NDArray[np.complex128]:
        return np.polyval(self.num, s) / np.polyval(self.den, s)


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens: list[tuple[str, str, int]] = []
        pos = 0
        for m in _TOKEN.finditer(text):
            if m.group(4):
                self._fail(f"unexpected {m.group(4)!r}", m.start(4))
            kind = "num" if m.group(1) else "op" if m.group(2) else "s"
            self.tokens.append((kind, m.group(1) or m.group(2) or "s", m.start()))
            pos = m.end()
        if text[pos:].strip():
            self._fail(f"unexpected {text[pos:].strip()[0]!r}", pos)
        self.i = 0

    def _fail(self, what: str, at: int) -> None:
        raise DesignError(f"compensator {self.text!r}: {what} at character {at + 1}; expected a "
                          "rational expression in s such as \"(30*s + 1)/s^4\"")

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

    def parse(self) -> Rational:
        if not self.tokens:
            self._fail("the expression is empty", 0)
        value = self.expr()
        tok = self.peek()
        if tok is not None:
            self._fail(f"unexpected {tok[1]!r}", tok[2])
        return value

    def expr(self) -> Rational:
        value = self.term()
        while (tok := self.peek()) is not None and tok[1] in "+-" and tok[0] == "op":
            self.take()
            value = value + self.term() if tok[1] == "+" else value - self.term()
        return value

    def term(self) -> Rational:
        value = self.factor()
        while (tok := self.peek()) is not None and tok[1] in ("*", "/"):
            self.take()
            rhs = self.factor()
            if tok[1] == "*":
                value = value * rhs
            else:
                try:
                    value = value / rhs
                except ZeroDivisionError:
                    self._fail("division by zero", tok[2])
        return value

    def factor(self) -> Rational:
        tok = self.peek()
        if tok is not None and tok[1] in ("+", "-") and tok[0] == "op":
            self.take()
            value = self.factor()
            return -value if tok[1] == "-" else value
        return self.power()

    def power(self) -> Rational:
        base = self.atom()
        tok = self.peek()
        if tok is not None and tok[1] in ("^", "**"):
            self.take()
            sign = 1
            nxt = self.peek()
            if nxt is not None and nxt[1] == "-":
                self.take()
                sign = -1
            exp = self.take()
            if exp[0] != "num" or not re.fullmatch(r"\d+", exp[1]):
                self._fail(f"the exponent must be a whole number, not {exp[1]!r}", exp[2])
            k = sign * int(exp[1])
            if k < 0 and not np.any(base.num):
                self._fail("zero to a negative power", exp[2])
            return base**k
        return base

    def atom(self) -> Rational:
        tok = self.take()
        if tok[0] == "num":
            return Rational(np.array([float(tok[1])]), np.array([1.0]))
        if tok[0] == "s":
            return Rational(np.array([1.0, 0.0]), np.array([1.0]))
        if tok[1] == "(":
            value = self.expr()
            self.take(")")
            return value
        self._fail(f"unexpected {tok[1]!r}", tok[2])
        raise AssertionError


def parse_compensator(text: str) -> Rational:
    """A compensator C(s) from text; a malformed one is a :class:`DesignError`."""
    value = _Parser(text).parse().normalized()
    if not np.any(value.den):
        raise DesignError(f"compensator {text!r}: the denominator is zero")
    if len(value.num) > len(value.den):
        raise DesignError(f"compensator {text!r}: improper (more zeros than poles); add "
                          "roll-off poles")
    return value
