"""Parsing quantities at the boundary (hand-worked conversions)."""

import inspect
import math
import re
import subprocess
import sys
import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cellact import units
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


# --- the grammar: every spelling in use, and hostile text -----------------------------------

@pytest.mark.parametrize(
    ("raw", "kind", "si"),
    [
        ("0.01 N*mm*s/rad", "rotational_damping", 1e-5),
        ("80 micron", "small_length", 80e-6),
        ("80 μm", "small_length", 80e-6),  # Greek mu, not the micro sign
        ("1e-5 s", "time", 1e-5),
        ("2 1/s", "rate", 2.0),
        ("2 s^-1", "rate", 2.0),
        ("2 s**-1", "rate", 2.0),
        ("2 s⁻¹", "rate", 2.0),
        ("150 V", "voltage", 150.0),
        ("11 N/m", "stiffness", 11.0),
        ("-5 deg", "angle", math.radians(-5)),
        ("+5 deg", "angle", math.radians(5)),
        ("5 °", "angle", math.radians(5)),
        ("4.3 g·mm²", "inertia", 4.3e-9),  # as format_quantity shows it
        ("4.3 g * mm ^ 2", "inertia", 4.3e-9),
        ("4.3 g mm^2", "inertia", 4.3e-9),
        ("12N/mm", "stiffness", 12e3),
        ("  12 N/mm\t", "stiffness", 12e3),
        ("12 N / mm", "stiffness", 12e3),
        (".5 mm", "length", 0.5e-3),
        ("5. mm", "length", 5e-3),
        ("1E3 mm", "length", 1.0),
        ("1 kg/(m*s^2)", "modulus", 1.0),
        ("1 (N*s)/m", "damping", 1.0),
        ("1 N/(m/s)", "damping", 1.0),
        ("3 N m/rad", "torsional_stiffness", 3.0),
        ("1 kJ/m^3", "energy_density", 1e3),
        ("1 kJ/m³", "energy_density", 1e3),
        ("0 N/mm", "stiffness", 0.0),
        ("1e308 N/m", "stiffness", 1e308),
        ("2.2250738585072014e-308 N/m", "stiffness", 2.2250738585072014e-308),
    ],
)
def test_spellings_in_use(raw, kind, si):
    assert parse_quantity(raw, kind, "x") == pytest.approx(si, rel=1e-12, abs=0)


LONG = "1" * 5000 + " N/mm"

# (text, what the message says after "layer2.k_x = "), all read as a stiffness
HOSTILE = [
    ("10**10**10 N/mm", "'10**10**10 N/mm': cannot read it as a quantity (unexpected '*' at "
                        "character 3: arithmetic is not evaluated"),
    ("1/0 N/mm", "unexpected '/' at character 2: arithmetic is not evaluated"),
    ("2**1000 V", "unexpected '*' at character 2: arithmetic is not evaluated"),
    ("12 * 3 N/mm", "unexpected '*' at character 4: arithmetic is not evaluated"),
    ("12+3 N/mm", "unexpected '+' at character 3: arithmetic is not evaluated"),
    ("12-3 N/mm", "unexpected '-' at character 3: arithmetic is not evaluated"),
    ("12 N/mm*2", "a number at character 9 inside the unit"),
    ("12 N/mm + 1 N/mm", "unexpected '+' at character 9"),
    ("(12 N/mm", "it does not start with a number; found '(' at character 1"),
    ("12 (N/mm", "the '(' is not closed"),
    ("12 N/(mm", "the '(' is not closed"),
    ("12 N/mm)", "unexpected ')' at character 8"),
    ("12 N/((mm))", "parentheses nested at character 7; at most one level"),
    ("12 (N/(mm))", "parentheses nested at character 7; at most one level"),
    ("13−1 N/mm", "unexpected '−' at character 3 (a Unicode dash; write the ASCII '-')"),
    ("−5 N/mm", "it starts with '−' at character 1 (a Unicode dash"),
    ("12 3 N/mm", "a second number at character 4; expected one number and its unit"),
    ("12 1 N/mm", "a second number at character 4"),
    ("12 .5 N/mm", "a second number at character 4"),
    (LONG, "'1111111111111111111111111111111111111111'… (5005 characters): cannot read it as a "
           "quantity (longer than 200 characters)"),
    ("1 " + "N*" * 100 + "N/m^101", "longer than 200 characters"),
    ("1" * 41 + " N/mm", "the number has 41 digits; at most 40 are read"),
    ("0." + "0" * 50 + "1 N/mm", "the number has 52 digits"),
    ("nan N/mm", "'nan N/mm': expected a finite value"),
    ("NaN N/mm", "expected a finite value"),
    ("inf N/mm", "expected a finite value"),
    ("-Infinity N/mm", "expected a finite value"),
    ("1e400 N/mm", "'1e400 N/mm': expected a finite value"),
    ("1e308 kN/mm", "1e308 kN/mm: expected a finite value (it is inf N/m)"),
    ("1e-400 N/mm", "the number is too small to be represented"),
    ("1e-320 N/mm", "the number is too small to be represented"),
    ("1e-300 pN/km^4*m^3", "too small to be represented in N/m"),
    ("1e9999 N/mm", "the exponent 9999 has more than 3 digits"),
    ("", "'': cannot read it as a quantity (it is empty)"),
    ("   ", "(it is empty)"),
    ("N/mm", "it does not start with a number; found 'N' at character 1"),
    ("12 furlongz/mm", "'12 furlongz/mm': cannot read it as a quantity (unknown unit "
                       "'furlongz'; did you mean 'furlong'"),
    ("12 blorps", "unknown unit 'blorps'"),
    ("12 N/mm2", "unknown unit 'mm2'; for a power write mm^2"),
    ("12 N/mm^5", "the power 5 at character 9 is too large; powers are whole numbers from -4 "
                  "to 4"),
    ("12 N/mm^-5", "the power -5 at character 9 is too large"),
    ("12 N/mm^99999999999", "the power 99999999 at character 9 is too large"),
    ("12 N/mm^2.5", "unexpected '.' at character 10"),
    ("12 N/mm^x", "the power at character 8 is not a whole number"),
    ("12 N/mm⁵", "the power 5 at character 8 is too large"),
    ("12 N/", "the unit ends too soon"),
    ("12 N//mm", "unexpected '/' at character 6"),
    ("12 N*", "the unit ends too soon"),
    ("12 /mm", "unexpected '/' at character 4"),
    ("12 N/mm\n", None),  # surrounding blanks are stripped: accepted
    ("12\nN/mm", "unexpected '\\n' at character 3"),
    ("1_000 N/mm", "unexpected '_' at character 2"),
    ("１２ N/mm", "it does not start with a number; found '１' at character 1"),
    ("١٢ N/mm", "it does not start with a number"),
    ("0x10 N/mm", "unknown unit 'x10'"),
    ("12 %", "unexpected '%' at character 4"),
    ("12 N/mm ± 5 %", "unexpected '±' at character 9"),
    ("12 N/mm; import os", "unexpected ';' at character 8"),
    ("__import__('os') N/mm", "it does not start with a number; found '_'"),
    ("12 N/m/m", "12 N/m/m: expected a stiffness ([force]/[length])"),
    ("12 " + "N*" * 40 + "N", "layer2.k_x = 12 N*N*N*N*N*N*N*N*N*N*N*N*N*N*N*N*N*N*N… (84 "
                               "characters): expected a stiffness ([force]/[length])"),
    ("8 m/m", "cannot read it as a quantity (the unit cancels out)"),
    ("12 degC*m", "12 degC*m: expected a stiffness ([force]/[length])"),
    ("12 " + "a" * 41, "a unit name longer than 40 characters"),
    ("12 N/mm\x00", "unexpected '\\x00' at character 8"),
    ("12 \ud800", "unexpected '\\ud800' at character 4"),
]


@pytest.mark.parametrize(("raw", "message"), HOSTILE, ids=[f"{i}" for i in range(len(HOSTILE))])
def test_hostile_quantities(raw, message):
    if message is None:
        assert parse_quantity(raw, "stiffness", "layer2.k_x") == 12e3
        return
    with pytest.raises(DesignError) as info:
        parse_quantity(raw, "stiffness", "layer2.k_x")
    text = str(info.value)
    assert type(info.value) is DesignError
    assert text.startswith("layer2.k_x = ")
    assert message in text
    assert len(text.splitlines()) == 1 and len(text) < 400
    if "cannot read it as a quantity" in text:
        assert text.endswith('expected a stiffness such as "12 N/mm"')


def test_hostile_table_is_fast():
    start = time.perf_counter()
    for raw, _ in HOSTILE * 5:
        try:
            parse_quantity(raw, "stiffness", "layer2.k_x")
        except DesignError:
            pass
    assert time.perf_counter() - start < 5.0  # a generous bound: each case takes ~0.1 ms


@pytest.mark.parametrize("raw", [True, None, [1], {"a": 1}, b"12 N/mm", 10**5000, 1e400],
                         ids=["bool", "none", "list", "table", "bytes", "huge int", "float"])
def test_not_a_string(raw):
    with pytest.raises(DesignError, match=r"^x = .{1,60}: expected a stiffness .*with its unit"):
        parse_quantity(raw, "stiffness", "x")


def test_bad_text_does_not_import_pint():
    # a text refused by the grammar is refused before the registry is built
    code = ("import sys\nfrom cellact.units import parse_quantity\nfrom cellact.errors import "
            "DesignError\ntry:\n    parse_quantity('10**10 N/mm', 'stiffness', 'k')\n"
            "except DesignError:\n    pass\nassert 'pint' not in sys.modules, 'pint imported'\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr


def test_limits_are_documented_constants():
    assert (units.MAX_LENGTH, units.MAX_DIGITS, units.MAX_POWER) == (200, 40, 4)
    for name in ("MAX_LENGTH", "MAX_DIGITS", "MAX_EXPONENT_DIGITS", "MAX_POWER",
                 "MAX_NAME_LENGTH"):
        assert "#: " in inspect.getsource(units).split(f"\n{name} =")[0].rsplit("\n", 2)[-1]


# --- properties ------------------------------------------------------------------------------

GRAMMAR_ALPHABET = "0123456789.eE+- */^()·²⁻NmkgsuµVdrad%°\t"


@settings(max_examples=300, deadline=None)
@given(raw=st.one_of(st.text(max_size=60), st.text(GRAMMAR_ALPHABET, max_size=40)),
       kind=st.sampled_from(sorted(units.KINDS)))
def test_any_text_is_a_finite_float_or_a_design_error(raw, kind):
    try:
        value = parse_quantity(raw, kind, "x")
    except DesignError as exc:
        assert len(str(exc).splitlines()) == 1
    else:
        assert isinstance(value, float) and math.isfinite(value)


normal_floats = st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=False)


@settings(max_examples=300, deadline=None)
@given(value=normal_floats, kind=st.sampled_from(sorted(units.KINDS)))
def test_format_si_round_trips_any_float(value, kind):
    assert parse_quantity(format_si(value, kind), kind, "x") == value


# unit spellings of each kind, and their factor to SI written by hand
KNOWN_UNITS = [("mm", "length", 1e-3), ("um", "small_length", 1e-6), ("µm", "length", 1e-6),
               ("micron", "length", 1e-6), ("g", "mass", 1e-3), ("kg", "mass", 1.0),
               ("N/mm", "stiffness", 1e3), ("N/um", "stiffness", 1e6), ("GPa", "modulus", 1e9),
               ("MPa", "stress", 1e6), ("V", "voltage", 1.0), ("pm/V", "piezo_coefficient", 1e-12),
               ("g*mm^2", "inertia", 1e-9), ("s", "time", 1.0), ("ms", "time", 1e-3),
               ("1/s", "rate", 1.0), ("Hz", "frequency", 1.0), ("N*s/m", "damping", 1.0)]


@settings(max_examples=200, deadline=None)
@given(value=st.floats(min_value=-1e250, max_value=1e250, allow_nan=False,
                       allow_subnormal=False).filter(lambda v: v == 0 or abs(v) > 1e-250),
       unit=st.sampled_from(KNOWN_UNITS))
def test_a_number_with_a_known_unit(value, unit):
    name, kind, factor = unit
    assert parse_quantity(f"{value!r} {name}", kind, "x") == pytest.approx(value * factor,
                                                                         rel=1e-14, abs=0)


# --- through the command line ------------------------------------------------------------------

@pytest.mark.parametrize(
    ("args", "message"),
    [(["validate", "--set", "layer2.k_x=10**10**10 N/mm"],
      "error: layer2.k_x = '10**10**10 N/mm': cannot read it as a quantity"),
     (["statics", "--voltage", "10**10**10 V"],
      "error: --voltage = '10**10**10 V': cannot read it as a quantity"),
     (["validate", "--set", "layer2.k_x=1/0 N/mm"], "arithmetic is not evaluated"),
     (["validate", "--set", f"layer2.k_x='{'9' * 5000} N/mm'"], "longer than 200 characters"),
     (["validate", "--set", "layer2.k_x=13−1 N/mm"], "a Unicode dash"),
     (["validate", "--set", "layer2.k_x=12 3 N/mm"], "a second number"),
     (["validate", "--set", "layer2.k_x=1e400 N/mm"], "expected a finite value"),
     (["statics", "--voltage", "(150 V"], "does not start with a number")],
)
def test_hostile_quantities_on_the_command_line(refused, args, message):
    refused(args, message)


def test_five_thousand_digits_unquoted_in_set(cli):
    # tomllib's int() of over 4300 digits is a plain ValueError: the value is then text
    run = cli("validate", "--set", f"layer2.k_x={'9' * 5000} N/mm")
    assert run.code == 2 and "longer than 200 characters" in run.stderr


@pytest.mark.parametrize(("unit", "kind", "factor"), [
    ("mm", "length", 1e-3), ("um", "length", 1e-6), ("µm", "length", 1e-6),
    ("ms", "time", 1e-3), ("kV", "voltage", 1e3), ("um/V", "displacement_per_volt", 1e-6),
    (" s ", "time", 1.0)])
def test_parse_unit(unit, kind, factor):
    from cellact.units import parse_unit

    assert parse_unit(unit, kind, "u") == pytest.approx(factor, rel=1e-12)


@pytest.mark.parametrize(("unit", "message"), [
    ("", "u = '': cannot read it as a unit (it is empty); expected a unit of a length such as "
         "'mm'"),
    ("N", "u = 'N': expected a unit of a length ([length]), such as 'mm'"),
    ("1/0 m", "cannot read it as a unit"),
    ("10**10 m", "cannot read it as a unit"),
    ("furlongz", "unknown unit 'furlongz'"),
    ("m" * 300, "longer than 200 characters"),
    (3, "u = 3: expected a unit of a length as text, e.g. 'mm'")])
def test_parse_unit_refuses(unit, message):
    from cellact.units import parse_unit

    with pytest.raises(DesignError, match=re.escape(message)):
        parse_unit(unit, "length", "u")
