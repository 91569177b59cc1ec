"""The compensator parser is bounded: hostile text ends in one-line DesignErrors, at once."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cellact.design import compensator
from cellact.design.compensator import PAPER_COMPENSATOR, Rational, parse_compensator
from cellact.errors import DesignError

# (text, a part of the message)
HOSTILE = [
    ("1/(s+1)^1000000", "the exponent 1000000 at character 9 is too large (at most 12)"),
    ("s^13", "the exponent 13 at character 3 is too large (at most 12)"),
    ("1/s^-13", "the exponent 13 at character 6 is too large"),
    ("s**99999999999999999999999", "the exponent 999999999999 at character 4 is too large"),
    ("1/(s+1)^12^12", "unexpected '^' at character 11"),
    ("(" * 33 + "s" + ")" * 33 + "/(s+1)^2", "a parenthesis at character 33 nested more than 32 "
                                           "deep"),
    ("(" * 5000 + "s" + ")" * 5000, "(10001 characters): longer than 1000 characters"),
    ("(" * 100 + "s", "a parenthesis at character 33 nested more than 32 deep"),
    ("(" * 401 + "s", "more than 400 tokens"),
    ("-" * 600 + "1", "more than 400 tokens"),
    ("+".join(["1/(s+1)"] * 80), "more than 400 tokens"),
    ("1/((s+1)^12*(s+1)^12*(s+1))", "the degree would reach 25 at character 21 (at most 24)"),
    ("1/((s+1)^5)^5", "the degree would reach 25 at character 13 (at most 24)"),
    ("+".join(f"1/(s+{i})" for i in range(1, 27)), "the degree would reach 25"),
    ("0", "'0': the compensator is zero"),
    ("0*s/(s+1)", "the compensator is zero"),
    ("(s-s)/(s+1)", "the compensator is zero"),
    ("1e-320/(s+1)", "the number '1e-320' at character 1 is too small to be represented"),
    ("1e-400/(s+1)", "the number '1e-400' at character 1 is too small"),
    ("1e-200*1e-200/(s+1)", "the compensator is zero"),  # the product underflows
    ("1e-300/(1e10*s+1)", "a coefficient is too small to be represented exactly"),
    ("inf", "'inf' at character 1 is not a finite number"),
    ("1/(s+Infinity)", "'Infinity' at character 6 is not a finite number"),
    ("nan*s/(s+1)", "'nan' at character 1 is not a finite number"),
    ("1e999/(s+1)", "the number '1e999' at character 1 is not finite"),
    ("1e99999/(s+1)", "the number '1e99999' at character 1 is out of the float range"),
    ("1e300*1e300/(s+1)", "the coefficients are not finite"),
    ("1" * 41 + "/(s+1)", "a number of 41 digits at character 1 (at most 40)"),
    ("", "'': the expression is empty"),
    ("   \t\n", "the expression is empty"),
    ("(s+1", "the expression ends too soon"),
    ("s)", "unexpected ')' at character 2"),
    ("s^1.5", "the exponent must be a whole number, not '1.5'"),
    ("s^s", "the exponent must be a whole number, not 's'"),
    ("2*x", "unexpected 'x' at character 3"),
    ("3 4", "unexpected '4' at character 3"),
    ("__import__('os')", "unexpected '_' at character 1"),
    ("1/(s-s)", "division by zero at character 2"),
    ("0^-1", "zero to a negative power"),
    ("s^2+1", "improper (more zeros than poles)"),
    ("s−1", "unexpected '−' at character 2"),
    ("١/(s+1)", "unexpected '١' at character 1"),
    ("1_0/(s+1)", "unexpected '_' at character 2"),
    ("1/(1e-200*1e-200*s + 1e-200*1e-200)", "division by zero"),
]


@pytest.mark.parametrize(("text", "message"), HOSTILE, ids=[f"{i}" for i in range(len(HOSTILE))])
def test_hostile_compensators(text, message):
    with pytest.raises(DesignError) as info:
        parse_compensator(text)
    got = str(info.value)
    assert type(info.value) is DesignError
    assert got.startswith("compensator ")
    assert message in got
    assert len(got.splitlines()) == 1 and len(got) < 400


def test_hostile_table_is_fast():
    start = time.perf_counter()
    for text, _ in HOSTILE * 5:
        with pytest.raises(DesignError):
            parse_compensator(text)
    assert time.perf_counter() - start < 5.0  # a generous bound: each case takes ~1 ms


@pytest.mark.parametrize("text", [None, 3, b"1/s", ["1/s"]])
def test_not_a_string(text):
    with pytest.raises(DesignError, match="expected a string"):
        parse_compensator(text)


@pytest.mark.parametrize(
    ("text", "value_at_2"),
    [(PAPER_COMPENSATOR, (61 / 16) * 1e9 / 1.012**3),
     ("(" * 31 + "1/(s+1)" + ")" * 31, 1 / 3),  # as deep as allowed
     ("1/(s+1)^12/(s+2)^12", 1 / 3**12 / 4**12),  # degree 24
     ("---1/(s+1)", -1 / 3), ("+1/(s + +1)", 1 / 3), ("1/(s+1)\n + 2/(s+1)", 1.0),
     ("2.5e-3/(.5*s + 1.)", 2.5e-3 / 2), ("s**-2", 0.25), ("1e308/(s+1)", 1e308 / 3)],
)
def test_limits_leave_real_compensators_alone(text, value_at_2):
    c = parse_compensator(text)
    assert complex(c(2.0)).real == pytest.approx(value_at_2, rel=1e-12)


def test_limits_are_module_constants():
    assert compensator.MAX_DEPTH == 32
    assert compensator.MAX_EXPONENT == 12
    assert compensator.MAX_DEGREE == 24
    assert compensator.MAX_LENGTH >= len(PAPER_COMPENSATOR) * 10
    assert compensator.MAX_TOKENS >= 100


# --- properties ------------------------------------------------------------------------------

ALPHABET = "s0123456789.eE+-*/^() \t"


def _finite_or_design_error(text: str) -> None:
    try:
        c = parse_compensator(text)
    except DesignError as exc:
        assert len(str(exc).splitlines()) == 1
    else:
        assert isinstance(c, Rational)
        assert np.all(np.isfinite(c.num)) and np.all(np.isfinite(c.den))
        assert len(c.num) <= len(c.den) <= compensator.MAX_DEGREE + 1
        assert c.den[0] == 1.0 and np.any(c.num)


@settings(max_examples=300, deadline=None)
@given(text=st.one_of(st.text(max_size=80), st.text(ALPHABET, max_size=80)))
def test_any_text_is_a_rational_or_a_design_error(text):
    _finite_or_design_error(text)


# A grammar of rational expressions with positive coefficients and no subtraction: no
# cancellation, so the degrees are known, and every polynomial is positive at s > 0. Each
# example is (text, its value at s = 1 computed from the tree, numerator degree, denominator
# degree).
_S = 1.0


@st.composite
def _leaf(draw):
    if draw(st.booleans()):
        return "s", _S, 1, 0
    x = draw(st.floats(min_value=0.1, max_value=10.0))
    return repr(x), x, 0, 0


def _combine(children):
    def binary(a, b, op):
        (ta, va, na, da), (tb, vb, nb, db) = a, b
        if op == "+":
            return f"{ta} + {tb}", va + vb, max(na + db, nb + da), da + db
        if op == "*":
            return f"({ta})*({tb})", va * vb, na + nb, da + db
        return f"({ta})/({tb})", va / vb, na + db, da + nb

    def power(a, k):
        t, v, n, d = a
        n, d = (n * k, d * k) if k > 0 else (d * -k, n * -k)
        return f"({t})^{k}", v**k, n, d

    pairs = st.tuples(children, children, st.sampled_from("+*/")).map(lambda x: binary(*x))
    powers = st.tuples(children, st.sampled_from([-3, -2, -1, 2, 3])).map(lambda x: power(*x))
    return pairs | powers


_trees = st.recursive(_leaf(), _combine, max_leaves=8)


@st.composite
def proper_rationals(draw):
    """A proper rational expression in s and its value at s = 1."""
    text, value, n, d = draw(_trees.filter(lambda t: max(t[2], t[3]) <= 12))
    if n > d:  # roll-off poles make it proper
        text, value, d = f"({text})/(s + 1)^{n - d}", value / (_S + 1) ** (n - d), n
    return text, value


@settings(max_examples=200, deadline=None)
@given(case=proper_rationals())
def test_generated_rationals_parse_and_evaluate(case):
    text, value = case
    c = parse_compensator(text)
    at_1 = complex(c(1.0))
    assert math.isfinite(at_1.real) and at_1.imag == 0
    assert at_1.real == pytest.approx(value, rel=1e-8)
    # off the round frequencies: a generated (1 + s*s) has its poles at s = ±j exactly
    assert np.all(np.isfinite(c(1j * np.logspace(-2.0123457, 3.0123457, 11))))


# --- through the command line ------------------------------------------------------------------

@pytest.mark.parametrize(
    ("args", "message"),
    [(["servo", "--compensator", "1/(s+1)^1000000"],
      "error: compensator '1/(s+1)^1000000': the exponent 1000000 at character 9 is too large"),
     (["servo", "--compensator", "(" * 100 + "s" + ")" * 100], "nested more than 32 deep"),
     (["servo", "--compensator", "0"], "the compensator is zero"),
     (["servo", "--compensator", "1e-320/(s+1)"], "too small"),
     (["servo", "--compensator", "inf"], "is not a finite number"),
     (["servo", "--compensator", " "], "the expression is empty"),
     (["validate", "--set", "servo.compensator=1/(s+1)^1000000"], "is too large (at most 12)")],
)
def test_hostile_compensators_on_the_command_line(refused, args, message):
    refused(args, message)
