"""Generated hostile inputs through the functions the command line calls.

Design tables (the real keys given random types and values), design text, ``--set``
overrides, quantity strings, compensator strings and CSV records: each either gives a result
or raises a member of cellact's error family, never another exception (and no warning:
warnings are errors in this suite). Bounded (at most 100 examples each) and derandomized, so
that the suite stays fast and every run tries the same inputs.
"""

from __future__ import annotations

import math
import string
import tempfile
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cellact import designs
from cellact.design.compensator import Rational, parse_compensator
from cellact.design.file import apply_overrides, design_from_table, loads_design
from cellact.errors import CellactError
from cellact.measure.frf import estimate_frf
from cellact.measure.readers import Columns, read_record
from cellact.measure.records import TimeRecord
from cellact.units import KINDS, parse_number, parse_quantity

FUZZ = settings(max_examples=80, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

PROTOTYPE = designs.path("paper_prototype").read_text(encoding="utf-8")
TABLE = tomllib.loads(PROTOTYPE)

#: The key paths of the prototype and a few more of real design objects.
KEYS = sorted({f"{top}.{k}" for top, sub in TABLE.items() if isinstance(sub, dict)
               for k in sub} | {"name", "description", "reference", "chain.units",
                                "layer2.flexure.thickness", "layer2.kind", "load.kind",
                                "load.mass", "load.masses", "servo.compensator",
                                "servo.input", "stack.film_count", "layer3"})

_scalars = st.one_of(
    st.text(max_size=30),
    st.sampled_from(["8 deg", "12 N/mm", "0.1 mm", "rhombus", "lumped", "mass", "", "nan",
                     "1/(s+1)", "10**10 N/mm", "1e999 V", "-3 g", "150 V"]),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([0, 1, 6, 10**6, 10**6 + 1, 10**400, -1]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.datetimes(),
)
_values = st.recursive(_scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=12)


def _ok_or_cellact(func: Any, *args: Any, **kwargs: Any) -> Any:
    try:
        return func(*args, **kwargs)
    except CellactError:
        return None


def _set(table: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    out = apply_overrides(table, [])
    node = out
    parts = path.split(".")
    for name in parts[:-1]:
        child = node.setdefault(name, {})
        if not isinstance(child, dict):
            node[name] = child = {}
        node = child
    node[parts[-1]] = value
    return out


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(KEYS), _values), min_size=1, max_size=4))
def test_design_tables_with_random_values(changes: list[tuple[str, Any]]) -> None:
    table = TABLE
    for key, value in changes:
        table = _set(table, key, value)
    _ok_or_cellact(design_from_table, table)


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(KEYS), _values), min_size=1, max_size=3))
def test_design_text_with_random_values(changes: list[tuple[str, Any]]) -> None:
    table = TABLE
    for key, value in changes:
        table = _set(table, key, value)
    try:
        text = tomli_w.dumps(table)
    except (TypeError, ValueError):  # a value TOML cannot hold (a float key, a None)
        return
    _ok_or_cellact(loads_design, text)


_toml_chars = string.ascii_letters + string.digits + " =[]{}.,\"'#\n\t-+_:" + "\u2212µ\x00"


@FUZZ
@given(st.text(alphabet=_toml_chars, max_size=300))
def test_random_design_text(text: str) -> None:
    _ok_or_cellact(loads_design, PROTOTYPE + "\n" + text)
    _ok_or_cellact(loads_design, text)


_set_chars = string.ascii_letters + string.digits + " =[]{}.,\"'*/^()-+_µ°\u2212"


@FUZZ
@given(st.one_of(st.sampled_from(KEYS), st.text(alphabet=_set_chars, max_size=20)),
       st.text(alphabet=_set_chars, max_size=60))
def test_set_overrides(key: str, value: str) -> None:
    _ok_or_cellact(loads_design, PROTOTYPE, overrides=[f"{key}={value}"])


_quantity_chars = string.digits + ".eE+-*/^() \tNmgkdesVHzPaµ°radu\u2212⁻²³"


@FUZZ
@given(st.text(alphabet=_quantity_chars, max_size=40), st.sampled_from(sorted(KINDS)))
def test_quantity_strings(text: str, kind: str) -> None:
    value = _ok_or_cellact(parse_quantity, text, kind, "x")
    assert value is None or math.isfinite(value)
    number = _ok_or_cellact(parse_number, text, "x")
    assert number is None or math.isfinite(number)


_compensator_chars = "s0123456789.eE+-*/^() "


@FUZZ
@given(st.text(alphabet=_compensator_chars, max_size=60))
def test_compensator_strings(text: str) -> None:
    result = _ok_or_cellact(parse_compensator, text)
    assert result is None or isinstance(result, Rational)


_cells = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-5, max_value=5).map(str),
    st.sampled_from(["", " ", "x", "nan", "1e999", "1,5", '"', "\u2212"]),
)
_headers = st.lists(st.sampled_from(
    ["time [s]", "time [ms]", "time", "voltage [V]", "voltage", "displacement [um]",
     "displacement", "displacement [N]", "t [1/0 s]", "x", ""]), min_size=1, max_size=4)


@FUZZ
@given(_headers, st.lists(st.lists(_cells, min_size=1, max_size=4), max_size=40),
       st.booleans())
def test_csv_records(headers: list[str], rows: list[list[str]], regular: bool) -> None:
    if regular:  # rows that are otherwise a good record: only the header and cells vary
        rows = [[f"{i / 1000:.3f}", f"{math.sin(i / 5):.4f}", *row[:1]] for i, row in
                enumerate(rows * 10)]
    text = "\n".join([",".join(headers)] + [",".join(r) for r in rows]) + "\n"
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "d.csv"
        path.write_text(text, encoding="utf-8")
        record = _ok_or_cellact(read_record, path, Columns(output_unit="um"))
        if isinstance(record, TimeRecord):
            _ok_or_cellact(estimate_frf, record, fmin=1.0)


@pytest.mark.parametrize("frequency", [0.0, 1.0, 499.0])
def test_frf_of_a_constant_or_a_sine_is_a_value_or_a_data_error(frequency: float) -> None:
    """Not generated: the signals the generated records most often reduce to (constant, and
    sines at the band's ends)."""
    t = np.arange(2000) / 1000.0
    x = np.sin(2 * np.pi * frequency * t)
    _ok_or_cellact(estimate_frf, TimeRecord(t, x, x, "generated"), fmin=1.0)


_loop_headers = st.lists(st.sampled_from(
    ["voltage [V]", "voltage [kV]", "voltage", "displacement [um]", "displacement [nm]",
     "displacement [V]", "disp (m)", "drive [mV]", "x", "", "voltage [m]"]),
    min_size=0, max_size=3)


@FUZZ
@given(_loop_headers, st.lists(st.lists(_cells, min_size=1, max_size=3), max_size=40),
       st.booleans(), st.integers(min_value=-1, max_value=70))
def test_loop_files(headers: list[str], rows: list[list[str]], regular: bool,
                    thresholds: int) -> None:
    """``fit-hysteresis``'s reader and fit on generated loop files: a fit or a cellact
    error, never another exception or a warning."""
    from cellact.analysis.hysteresis_fit import fit_hysteresis
    from cellact.measure.readers import read_loop

    if regular:  # a triangular sweep: only the header and the second column vary
        rows = [[f"{150 * (1 - abs(2 * ((i / 20) % 1) - 1)):.3f}", *row[:1]]
                for i, row in enumerate(rows * 4)]
    text = "\n".join([",".join(headers)] + [",".join(r) for r in rows]) + "\n"
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "loop.csv"
        path.write_text(text, encoding="utf-8")
        loop = _ok_or_cellact(read_loop, path)
    if loop is not None:
        fit = _ok_or_cellact(fit_hysteresis, *loop, thresholds)
        assert fit is None or all(math.isfinite(w) for w in fit.hysteresis.weights)
