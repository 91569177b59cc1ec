"""Parsing quantities at the boundary (hand-worked conversions)."""

import math

import pytest

from cellact.errors import DesignError
from cellact.units import format_quantity, format_si, parse_quantity


@pytest.mark.parametrize(
    ("raw", "kind", "si"),
    [
        ("12 N/mm", "stiffness", 12e3),
        ("8 deg", "angle", math.radians(8)),
        ("0.345 g", "mass", 0.345e-3),
        ("4.3 g*mm^2", "inertia", 4.3e-9),
        ("110 GPa", "modulus", 110e9),
        ("80 um", "small_length", 80e-6),
        ("80 µm", "small_length", 80e-6),
        ("650 pm/V", "piezo_coefficient", 650e-12),
        ("0.062 N/V", "force_per_volt", 0.062),
        ("13 N*mm/rad", "torsional_stiffness", 13e-3),
    ],
)
def test_parse_to_si(raw, kind, si):
    assert parse_quantity(raw, kind, "x") == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize(
    ("raw", "kind", "message"),
    [
        ("12 N", "stiffness", "x = 12 N: expected a stiffness ([force]/[length])"),
        ("12", "stiffness", "the unit is missing"),
        (12, "stiffness", "expected a stiffness with its unit, as a string"),
        ("12 blorps", "stiffness", "cannot read it as a quantity"),
        ("inf N/mm", "stiffness", "expected a finite value"),
    ],
)
def test_parse_errors(raw, kind, message):
    with pytest.raises(DesignError, match=message.replace("(", r"\(").replace(")", r"\)")
                       .replace("[", r"\[").replace("]", r"\]")):
        parse_quantity(raw, kind, "x")


@pytest.mark.parametrize("value", [0.345e-3, 4.3e-9, math.radians(8), 12e3, 1 / 3, 5.01e-3])
@pytest.mark.parametrize("kind", ["mass", "inertia", "angle", "stiffness", "length"])
def test_format_si_reads_back_exactly(value, kind):
    assert parse_quantity(format_si(value, kind), kind, "x") == value


def test_display_units():
    assert format_quantity(12e3, "stiffness") == "12 N/mm"
    assert format_quantity(80e-6, "small_length") == "80 µm"
    assert format_quantity(4.3e-9, "inertia") == "4.3 g·mm²"
