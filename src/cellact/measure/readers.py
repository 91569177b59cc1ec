"""Reading measured records: CSV, LabVIEW TDMS and LVM, Universal File Format 58.

Columns are chosen by name; a name matches its column with or without the column's unit
suffix (``displacement`` matches ``displacement [um]``). Units come from a bracketed suffix,
a TDMS ``unit_string`` property, or the options, and are parsed with pint (through
:func:`cellact.units.parse_quantity`). Every reader returns SI records, checked
(:func:`cellact.measure.records.check_time_record`).
"""

from __future__ import annotations

import csv
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cellact.errors import DataError, DesignError
from cellact.measure.records import FRFRecord, TimeRecord, check_time_record
from cellact.units import parse_quantity

__all__ = ["Columns", "read_record"]

_UNIT = re.compile(r"^\s*(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")
_KINDS = {"time": "time", "input": "voltage", "output": "length"}
_DEFAULT_UNITS = {"time": "s", "input": "V", "output": "m"}


@dataclass(frozen=True)
class Columns:
    """Which columns (or channels) hold time, input and output, and their units if given."""

    time: str | None = None
    input: str | None = None
    output: str | None = None
    time_unit: str | None = None
    input_unit: str | None = None
    output_unit: str | None = None


def _split_header(header: str) -> tuple[str, str | None]:
    m = _UNIT.match(header)
    return (m.group("name"), m.group("unit").strip()) if m else (header.strip(), None)


def _pick(headers: list[str], wanted: str | None, role: str, guesses: tuple[str, ...],
          source: str) -> int:
    names = [_split_header(h)[0].lower() for h in headers]
    if wanted is not None:
        for i, (h, n) in enumerate(zip(headers, names, strict=True)):
            if wanted.lower() in (h.strip().lower(), n):
                return i
        raise DataError(f"{source}: no column {wanted!r} for the {role}; the columns are "
                        f"{', '.join(repr(h) for h in headers)}")
    for i, n in enumerate(names):
        if any(g in n for g in guesses):
            return i
    raise DataError(f"{source}: cannot tell which column is the {role}; give --{role} "
                    f"(the columns are {', '.join(repr(h) for h in headers)})")


def _to_si(values: np.ndarray, unit: str | None, role: str, source: str) -> np.ndarray:
    unit = unit or _DEFAULT_UNITS[role]
    try:
        factor = parse_quantity(f"1 {unit}", _KINDS[role], f"{source}: {role} unit")
    except DesignError as exc:
        raise DataError(str(exc)) from None
    return values * factor


def _table(headers: list[str], data: np.ndarray, cols: Columns, source: str) -> TimeRecord:
    idx = {
        "time": _pick(headers, cols.time, "time", ("time", "x_value", "t"), source),
        "input": _pick(headers, cols.input, "input", ("volt", "input", "drive", "excit"), source),
        "output": _pick(headers, cols.output, "output", ("disp", "output", "position",
                                                          "response"), source),
    }
    units = {"time": cols.time_unit, "input": cols.input_unit, "output": cols.output_unit}
    values = {}
    for role, i in idx.items():
        unit = units[role] or _split_header(headers[i])[1]
        values[role] = _to_si(data[:, i].astype(float), unit, role, source)
    check_time_record(values["time"], {f"input {headers[idx['input']]!r}": values["input"],
                                       f"output {headers[idx['output']]!r}": values["output"]},
                      source)
    return TimeRecord(values["time"], values["input"], values["output"], source,
                      headers[idx["input"]], headers[idx["output"]])


def _numbers(rows: list[list[str]], source: str, first_line: int) -> np.ndarray:
    try:
        return np.array([[float(x) if x.strip() else np.nan for x in row] for row in rows
                         if any(c.strip() for c in row)])
    except ValueError as exc:
        raise DataError(f"{source}: a value is not a number ({exc}); data start at line "
                        f"{first_line}") from None


def _read_csv(path: Path, cols: Columns) -> TimeRecord:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if len(rows) < 2:
        raise DataError(f"{path}: expected a header row and data rows")
    headers = [h.strip() for h in rows[0]]
    data = _numbers(rows[1:], str(path), 2)
    if data.ndim != 2 or data.shape[1] != len(headers):
        raise DataError(f"{path}: rows have different numbers of values than the header "
                        f"({len(headers)} columns)")
    return _table(headers, data, cols, str(path))


def _read_lvm(path: Path, cols: Columns) -> TimeRecord:
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    ends = [i for i, line in enumerate(lines) if line.startswith("***End_of_Header***")]
    if not ends:
        raise DataError(f"{path}: not a LabVIEW measurement file (no ***End_of_Header***)")
    start = ends[-1] + 1
    while start < len(lines) and not lines[start].strip():
        start += 1
    sep = "\t"
    decimal = next((line.split(sep)[1].strip() for line in lines[:ends[0]]
                    if line.startswith("Decimal_Separator")), ".")
    headers = [h.strip() for h in lines[start].split(sep)]
    rows = [[x.replace(decimal, ".") for x in line.split(sep)] for line in lines[start + 1:]]
    rows = [r[: len(headers)] for r in rows if r and r[0].strip()]
    data = _numbers(rows, str(path), start + 2)
    if headers and headers[-1].lower() == "comment" and data.shape[1] < len(headers):
        headers = headers[:-1]
    if data.shape[1] != len(headers):
        raise DataError(f"{path}: data rows do not match the {len(headers)} column names")
    return _table(headers, data, cols, str(path))


def _read_tdms(path: Path, cols: Columns) -> TimeRecord:
    from nptdms import TdmsFile

    try:
        tdms = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises several types for bad files
        raise DataError(f"{path}: cannot read it as TDMS ({exc})") from None
    channels = {ch.name: ch for group in tdms.groups() for ch in group.channels()}
    names = list(channels)

    def channel(wanted: str | None, role: str, guesses: tuple[str, ...]):  # noqa: ANN202
        return channels[names[_pick(names, wanted, role, guesses, str(path))]]

    inp = channel(cols.input, "input", ("volt", "input", "drive", "excit"))
    out = channel(cols.output, "output", ("disp", "output", "position", "response"))
    values = {}
    rates = {}
    for role, ch, unit in (("input", inp, cols.input_unit), ("output", out, cols.output_unit)):
        unit = unit or ch.properties.get("unit_string") or _split_header(ch.name)[1]
        values[role] = _to_si(np.asarray(ch[:], dtype=float), unit, role, str(path))
        inc = ch.properties.get("wf_increment")
        rates[role] = None if inc is None else 1.0 / float(inc)
    if cols.time is not None or rates["input"] is None:
        t_ch = channel(cols.time, "time", ("time",))
        time = _to_si(np.asarray(t_ch[:], dtype=float), cols.time_unit
                      or t_ch.properties.get("unit_string"), "time", str(path))
    else:
        values = _common_rate(values, rates, str(path))
        rate = max(r for r in rates.values() if r is not None)
        time = np.arange(len(values["input"])) / rate
    check_time_record(time, values, str(path))
    return TimeRecord(time, values["input"], values["output"], str(path), inp.name, out.name)


def _common_rate(values: dict[str, np.ndarray], rates: Mapping[str, float | None],
                 source: str) -> dict[str, np.ndarray]:
    """Channels sampled at different rates are resampled to the highest (polyphase)."""
    from fractions import Fraction

    from scipy.signal import resample_poly

    if any(r is None for r in rates.values()):
        raise DataError(f"{source}: a channel has no sample rate (wf_increment); give --time")
    top = max(r for r in rates.values() if r is not None)
    out = {}
    for role, x in values.items():
        rate = rates[role]
        assert rate is not None
        if abs(rate - top) > 1e-9 * top:
            ratio = Fraction(top / rate).limit_denominator(1000)
            x = resample_poly(x, ratio.numerator, ratio.denominator)
        out[role] = x
    n = min(len(x) for x in out.values())
    if max(len(x) for x in out.values()) - n > 2:
        raise DataError(f"{source}: channels of different lengths after resampling")
    return {k: v[:n] for k, v in out.items()}


def _read_uff(path: Path, cols: Columns) -> TimeRecord | FRFRecord:
    import pyuff

    try:
        found = pyuff.UFF(str(path)).read_sets()
        found = [found] if isinstance(found, dict) else found  # one set comes unwrapped
        sets = [s for s in found if s.get("type") == 58]
    except Exception as exc:  # pyuff raises several types for bad files
        raise DataError(f"{path}: cannot read it as UFF ({exc})") from None
    if not sets:
        raise DataError(f"{path}: holds no type-58 records")
    frf = [s for s in sets if int(s.get("func_type", 0)) == 4]
    if frf:
        s = frf[0]
        return FRFRecord(np.asarray(s["x"], dtype=float), np.asarray(s["data"], dtype=complex),
                         str(path), estimator="from file")
    names = [str(s.get("id1", f"record {i + 1}")) for i, s in enumerate(sets)]
    inp = sets[_pick(names, cols.input, "input", ("volt", "input", "drive", "excit"), str(path))]
    out = sets[_pick(names, cols.output, "output", ("disp", "output", "position"), str(path))]
    values = {"input": _to_si(np.real(np.asarray(inp["data"])), cols.input_unit, "input",
                              str(path)),
              "output": _to_si(np.real(np.asarray(out["data"])), cols.output_unit, "output",
                               str(path))}
    rates = {"input": 1 / float(inp["abscissa_inc"]), "output": 1 / float(out["abscissa_inc"])}
    values = _common_rate(values, rates, str(path))
    time = np.arange(len(values["input"])) / max(rates.values())
    check_time_record(time, values, str(path))
    return TimeRecord(time, values["input"], values["output"], str(path), names[0], names[1])


_READERS = {".csv": _read_csv, ".lvm": _read_lvm, ".tdms": _read_tdms, ".uff": _read_uff,
            ".unv": _read_uff}


def read_record(path: str | Path, columns: Columns | None = None) -> TimeRecord | FRFRecord:
    """Read a measured record (time data, or an FRF from a UFF file)."""
    path = Path(path)
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        raise DataError(f"{path}: unknown data format; expected .csv, .tdms, .lvm or .uff/.unv")
    if not path.is_file():
        raise DataError(f"{path}: no such data file")
    try:
        return reader(path, columns or Columns())
    except UnicodeDecodeError:
        raise DataError(f"{path}: not a text file") from None
