"""Reading measured records: CSV, LabVIEW TDMS and LVM, Universal File Format 58.

Columns are chosen by name; a name matches its column with or without the column's unit
suffix (``displacement`` matches ``displacement [um]``). Units come from the options
(``Columns.time_unit`` ...: ``--time-unit``, ``--input-unit``, ``--output-unit``), else from
the file: a bracketed suffix of the header, a TDMS ``unit_string`` property, an LVM
``Y_Unit_Label``, a UFF units label. They are read by the unit rule of the quantity grammar
(:func:`cellact.units.parse_unit`). A column whose unit is said nowhere is refused: no
unit is assumed (data in ms or µm read as s or m would be off by 10³ to 10⁶). Time given by
the format as a sample interval (TDMS ``wf_increment``, UFF ``abscissa_inc`` of a time axis,
LVM ``X_Value`` with ``X_Dimension`` Time) is in seconds by the format's definition.

Every reader returns SI records, checked (:func:`cellact.measure.records.check_time_record`);
every way a file can be unreadable, malformed or unusable is a :class:`DataError`.
"""

from __future__ import annotations

import csv
import itertools
import logging
import math
import re
import stat
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cellact.errors import DataError, DesignError
from cellact.measure.records import FRFRecord, TimeRecord, check_time_record
from cellact.units import parse_unit

__all__ = ["Columns", "read_record", "read_loop", "MAX_LOOP_BYTES", "MAX_LOOP_ROWS"]

_UNIT = re.compile(r"^\s*(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")
_KINDS = {"time": "time", "input": "voltage", "output": "length"}
_EXAMPLES = {"time": "s", "input": "V", "output": "um"}
_GUESSES = {"time": ("time", "x_value", "t"), "input": ("volt", "input", "drive", "excit"),
            "output": ("disp", "output", "position", "response")}
#: Longest CSV field read, in characters (Python's csv module's own limit).
MAX_FIELD = csv.field_size_limit()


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
    if not headers:
        raise DataError(f"{source}: holds no columns or channels; expected time, input and "
                        "output")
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


def _factor(unit: str | None, role: str, source: str, column: str,
            what: str = "column") -> float:
    """The SI factor of a column's unit; a :class:`DataError` when it has none, or a unit
    that is not one of its kind. A unit label that is not a unit name as written (LabVIEW's
    ``Volts``) is tried in lower case too."""
    if unit is None or not unit.strip():
        name = _split_header(column)[0] or role
        raise DataError(f"{source}: the {role} {what} {column[:60]!r} has no unit; write it in "
                        f"the file (e.g. '{name[:20]} [{_EXAMPLES[role]}]') or give "
                        f"--{role}-unit")
    field = f"{source}: the {role} unit"
    try:
        return parse_unit(unit, _KINDS[role], field)
    except DesignError as exc:
        if unit.lower() != unit.strip():
            try:
                return parse_unit(unit.lower(), _KINDS[role], field)
            except DesignError:
                pass
        raise DataError(str(exc)) from None


def _to_si(values: np.ndarray, unit: str | None, role: str, source: str,
           column: str | None = None, what: str = "column") -> np.ndarray:
    return values * _factor(unit, role, source, column or role, what)


def _table(headers: list[str], data: np.ndarray, cols: Columns, source: str,
           file_units: Mapping[int, str] | None = None) -> TimeRecord:
    """A time record from a table of numbers; ``file_units`` are units the file gives for
    columns apart from their headers (an LVM's labels), by column index."""
    idx = {role: _pick(headers, getattr(cols, role), role, _GUESSES[role], source)
           for role in ("time", "input", "output")}
    _distinct(idx, headers, source)
    units = {"time": cols.time_unit, "input": cols.input_unit, "output": cols.output_unit}
    values, read = {}, {}
    for role, i in idx.items():
        unit = units[role] or _split_header(headers[i])[1] or (file_units or {}).get(i)
        values[role] = _to_si(data[:, i].astype(float), unit, role, source, headers[i])
        read[role] = str(unit)
    check_time_record(values["time"], {f"input {headers[idx['input']]!r}": values["input"],
                                       f"output {headers[idx['output']]!r}": values["output"]},
                      source)
    return TimeRecord(values["time"], values["input"], values["output"], source,
                      headers[idx["input"]], headers[idx["output"]], headers[idx["time"]],
                      (read["time"], read["input"], read["output"]))


def _distinct(idx: dict[str, int], headers: list[str], source: str) -> None:
    """One column for each of time, input and output."""
    roles = list(idx)
    for a, b in ((x, y) for i, x in enumerate(roles) for y in roles[i + 1:]):
        if idx[a] == idx[b]:
            raise DataError(f"{source}: the column {headers[idx[a]][:60]!r} is chosen for both "
                            f"the {a} and the {b}; give --{a} and --{b} as different columns")


def _numbers(rows: list[list[str]], source: str, first_line: int, ncols: int) -> np.ndarray:
    """The rows as a (rows, ncols) float array; blank rows are left out."""
    kept = []
    for k, row in enumerate(rows):
        if not any(c.strip() for c in row):
            continue
        if len(row) != ncols:
            raise DataError(f"{source}: line {first_line + k} has {len(row)} values; the header "
                            f"has {ncols} columns (rows have different numbers of values)")
        kept.append(row)
    if not kept:
        raise DataError(f"{source}: no data rows after the header; expected at least 16")
    try:
        return np.array([[float(x) if x.strip() else np.nan for x in row] for row in kept])
    except ValueError as exc:
        reason = str(exc)
        reason = reason if len(reason) < 80 else f"{reason[:80]}…"
        raise DataError(f"{source}: a value is not a number ({reason}); data start at line "
                        f"{first_line}") from None


def _read_csv(path: Path, cols: Columns) -> TimeRecord:
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except csv.Error as exc:
        if "field larger than field limit" in str(exc):
            raise DataError(f"{path}: a field longer than {MAX_FIELD} characters; expected "
                            "numbers separated by commas") from None
        raise DataError(f"{path}: not a readable CSV file ({exc})") from None
    if len(rows) < 2:
        raise DataError(f"{path}: expected a header row and data rows")
    headers = [h.strip() for h in rows[0]]
    if any(len(h) > 200 for h in headers):
        raise DataError(f"{path}: a column name longer than 200 characters; expected a header "
                        "row of names such as 'time [s]'")
    data = _numbers(rows[1:], str(path), 2, len(headers))
    return _table(headers, data, cols, str(path))


def _read_lvm(path: Path, cols: Columns) -> TimeRecord:
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    ends = [i for i, line in enumerate(lines) if line.startswith("***End_of_Header***")]
    if not ends:
        raise DataError(f"{path}: not a LabVIEW measurement file (no ***End_of_Header***)")
    start = ends[-1] + 1
    while start < len(lines) and not lines[start].strip():
        start += 1
    if start >= len(lines):
        raise DataError(f"{path}: a LabVIEW header and no column names or data after it; "
                        "expected a row of names and at least 16 rows of numbers")
    sep = "\t"
    decimal = _lvm_value(lines[:ends[0]], "Decimal_Separator") or ["."]
    point = decimal[0] if len(decimal[0]) == 1 else "."
    headers = [h.strip() for h in lines[start].split(sep)]
    if headers and headers[-1].lower() == "comment":
        headers = headers[:-1]  # the comment column holds text, when it holds anything
    if not headers or not any(headers):
        raise DataError(f"{path}: no column names after the header")
    rows = [[x.replace(point, ".") for x in line.split(sep)][: len(headers)]
            for line in lines[start + 1:]]
    data = _numbers(rows, str(path), start + 2, len(headers))
    return _table(headers, data, cols, str(path), _lvm_units(lines[:start], headers))


def _lvm_value(lines: list[str], key: str) -> list[str] | None:
    """The values of the last header line ``key\tv1\tv2...`` (None when there is none)."""
    found = None
    for line in lines:
        if line.startswith(key):
            parts = [v.strip() for v in line.split("\t")[1:]]
            found = [v for v in parts if v] or found
    return found


def _lvm_units(header: list[str], headers: list[str]) -> dict[int, str]:
    """Units of an LVM's columns from its channel header: ``Y_Unit_Label`` for the data
    columns in order, seconds for ``X_Value`` columns when ``X_Dimension`` says Time."""
    labels = _lvm_value(header, "Y_Unit_Label") or []
    x_dims = _lvm_value(header, "X_Dimension") or []
    units: dict[int, str] = {}
    k = 0
    for i, name in enumerate(headers):
        if name.lower().startswith("x_value"):
            if x_dims and x_dims[0].lower() == "time":
                units[i] = "s"
        else:
            if k < len(labels):
                units[i] = labels[k]
            k += 1
    return units


def _read_tdms(path: Path, cols: Columns) -> TimeRecord:
    from nptdms import TdmsFile
    from nptdms.log import log_manager

    level = log_manager.log_level
    log_manager.set_level(logging.CRITICAL)  # a damaged file is one error, not warnings
    try:
        tdms = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises several types for bad files
        raise DataError(f"{path}: cannot read it as TDMS ({_reason(exc)})") from None
    finally:
        log_manager.set_level(level)
    channels = {ch.name: ch for group in tdms.groups() for ch in group.channels()}
    names = list(channels)
    source = str(path)

    def channel(wanted: str | None, role: str):  # noqa: ANN202
        return channels[names[_pick(names, wanted, role, _GUESSES[role], source)]]

    inp = channel(cols.input, "input")
    out = channel(cols.output, "output")
    if inp is out:
        raise DataError(f"{source}: the channel {inp.name[:60]!r} is chosen for both the input "
                        "and the output; give --input and --output as different channels")
    values = {}
    read: dict[str, str] = {}
    rates: dict[str, float | None] = {}
    for role, ch, unit in (("input", inp, cols.input_unit), ("output", out, cols.output_unit)):
        unit = unit or _prop(ch, "unit_string") or _split_header(ch.name)[1]
        values[role] = _to_si(_samples(ch, source), unit, role, source, ch.name, "channel")
        read[role] = str(unit)
        inc = ch.properties.get("wf_increment")
        if inc is None:
            rates[role] = None
        else:  # wf_increment is in seconds (TDMS waveform attributes), unless wf_xunit_string
            t_unit = cols.time_unit or _prop(ch, "wf_xunit_string") or "s"
            step = _interval(inc, source, f"channel {ch.name[:60]!r} (wf_increment)")
            rates[role] = 1.0 / (step * _factor(t_unit, "time", source, ch.name, "channel"))
    if cols.time is not None or rates["input"] is None:
        t_ch = channel(cols.time, "time")
        unit = cols.time_unit or _prop(t_ch, "unit_string") or _split_header(t_ch.name)[1]
        time = _to_si(_samples(t_ch, source), unit, "time", source, t_ch.name, "channel")
        time_name, time_unit = t_ch.name, str(unit)
    else:
        values = _common_rate(values, rates, source)
        rate = max(r for r in rates.values() if r is not None)
        time = np.arange(len(values["input"])) / rate
        time_name, time_unit = "wf_increment", "s"
    check_time_record(time, values, source)
    return TimeRecord(time, values["input"], values["output"], source, inp.name, out.name,
                      time_name, (time_unit, read["input"], read["output"]))


def _prop(ch: object, key: str) -> str | None:
    """A TDMS channel's text property, or None when it is missing or blank."""
    value = getattr(ch, "properties", {}).get(key)
    return value if isinstance(value, str) and value.strip() else None


def _reason(exc: BaseException) -> str:
    """An exception of a file library as said in one line of an error."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 120 else f"{text[:120]}…"


def _samples(data: object, source: str, what: str | None = None) -> np.ndarray:
    """Samples as a float array; a :class:`DataError` when they are not numbers."""
    name = what or f"channel {getattr(data, 'name', '?')[:60]!r}"
    try:
        x = np.asarray(data[:] if hasattr(data, "properties") else data)  # type: ignore[index]
        if np.iscomplexobj(x):
            x = np.real(x)
        return np.asarray(x, dtype=float).ravel()
    except (TypeError, ValueError) as exc:
        raise DataError(f"{source}: {name} holds values that are not numbers "
                        f"({_reason(exc)})") from None


def _interval(raw: object, source: str, what: str) -> float:
    """A sample interval: a finite number greater than zero."""
    try:
        step = float(raw)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        step = float("nan")
    if not (np.isfinite(step) and step > 0 and 1.0 / step < float("inf")):
        raise DataError(f"{source}: {what} = {str(raw)[:40]}: expected a sample interval "
                        "greater than zero")
    return step


#: Largest ratio of two channels' sample rates that is resampled.
MAX_RATE_RATIO = 1000


def _common_rate(values: dict[str, np.ndarray], rates: Mapping[str, float | None],
                 source: str) -> dict[str, np.ndarray]:
    """Channels sampled at different rates are resampled to the highest (polyphase)."""
    from fractions import Fraction

    from scipy.signal import resample_poly

    if any(r is None for r in rates.values()):
        raise DataError(f"{source}: a channel has no sample rate (wf_increment); give --time")
    for role, x in values.items():
        if len(x) < 16:
            raise DataError(f"{source}: the {role} has {len(x)} samples; expected at least 16")
    top = max(r for r in rates.values() if r is not None)
    out = {}
    for role, x in values.items():
        rate = rates[role]
        assert rate is not None
        if abs(rate - top) > 1e-9 * top:
            if top / rate > MAX_RATE_RATIO:
                raise DataError(f"{source}: channels sampled at {rate:.6g} Hz and {top:.6g} Hz; "
                                f"expected rates at most {MAX_RATE_RATIO} times apart")
            ratio = Fraction(top / rate).limit_denominator(MAX_RATE_RATIO)
            x = resample_poly(x, ratio.numerator, ratio.denominator)
        out[role] = x
    n = min(len(x) for x in out.values())
    if max(len(x) for x in out.values()) - n > 2:
        raise DataError(f"{source}: channels of different lengths after resampling "
                        f"({', '.join(f'{k} {len(v)}' for k, v in out.items())} samples)")
    return {k: v[:n] for k, v in out.items()}


def _uff_label(s: dict[str, object], key: str) -> str | None:
    """A UFF units label, or None when it is missing, blank or ``NONE``."""
    value = s.get(key)
    if not isinstance(value, str) or value.strip().upper() in ("", "NONE"):
        return None
    return value.strip()


def _read_uff(path: Path, cols: Columns) -> TimeRecord | FRFRecord:
    import pyuff

    source = str(path)
    try:
        found = pyuff.UFF(source).read_sets()
        found = [found] if isinstance(found, dict) else found  # one set comes unwrapped
        sets = [s for s in found if isinstance(s, dict) and s.get("type") == 58]
    except Exception as exc:  # pyuff raises several types for bad files
        raise DataError(f"{path}: cannot read it as UFF ({_reason(exc)})") from None
    if not sets:
        raise DataError(f"{path}: holds no type-58 records")
    for s in sets:
        if "data" not in s or "abscissa_inc" not in s and "x" not in s:
            raise DataError(f"{path}: a type-58 record without data")
    frf = [s for s in sets if str(s.get("func_type", 0)).strip() == "4"]
    if frf:
        return _uff_frf(frf[0], cols, source)
    names = [str(s.get("id1", f"record {i + 1}")) for i, s in enumerate(sets)]
    i_in = _pick(names, cols.input, "input", _GUESSES["input"], source)
    i_out = _pick(names, cols.output, "output", _GUESSES["output"], source)
    if i_in == i_out:
        raise DataError(f"{source}: the record {names[i_in][:60]!r} is chosen for both the "
                        "input and the output; give --input and --output as different records")
    inp, out = sets[i_in], sets[i_out]
    values = {}
    read: dict[str, str] = {}
    rates: dict[str, float | None] = {}
    for role, s, unit, name in (("input", inp, cols.input_unit, names[i_in]),
                                ("output", out, cols.output_unit, names[i_out])):
        unit = unit or _uff_label(s, "ordinate_axis_units_lab")
        values[role] = _to_si(_samples(s["data"], source, f"record {name[:60]!r}"), unit, role,
                              source, name, "record")
        read[role] = str(unit)
        t_unit = cols.time_unit or _uff_label(s, "abscissa_axis_units_lab") or (
            "s" if str(s.get("abscissa_spec_data_type", "")).strip() == "17" else None)
        step = _interval(s.get("abscissa_inc"), source, f"record {name[:60]!r} abscissa_inc")
        rates[role] = 1.0 / (step * _factor(t_unit, "time", source, f"{name} abscissa",
                                            "record"))
    values = _common_rate(values, rates, source)
    time = np.arange(len(values["input"])) / max(r for r in rates.values() if r is not None)
    check_time_record(time, values, source)
    return TimeRecord(time, values["input"], values["output"], source, names[i_in],
                      names[i_out], "abscissa_inc", ("s", read["input"], read["output"]))


def _uff_frf(s: dict[str, object], cols: Columns, source: str) -> FRFRecord:
    """An FRF (type 58, function type 4): frequencies in Hz, the response in SI (m/V), from
    the record's units labels (ordinate / denominator) or ``--output-unit``/``--input-unit``."""
    name = str(s.get("id1", "FRF"))[:60]
    freq = _samples(s.get("x", []), source, f"FRF {name!r} frequencies")
    try:
        response = np.asarray(s["data"], dtype=complex).ravel()
    except (TypeError, ValueError) as exc:
        raise DataError(f"{source}: FRF {name!r} holds values that are not numbers "
                        f"({_reason(exc)})") from None
    f_unit = _uff_label(s, "abscissa_axis_units_lab")
    if f_unit is not None and f_unit.lower() != "hz":
        raise DataError(f"{source}: FRF {name!r} abscissa in {f_unit[:20]!r}; expected Hz")
    num = cols.output_unit or _uff_label(s, "ordinate_axis_units_lab")
    den = cols.input_unit or _uff_label(s, "orddenom_axis_units_lab")
    if num is None or den is None:
        raise DataError(f"{source}: the FRF {name!r} has no units (ordinate and denominator "
                        "labels); give --output-unit and --input-unit, e.g. um and V")
    factor = (_factor(num, "output", source, f"FRF {name}", "record")
              / _factor(den, "input", source, f"FRF {name}", "record"))
    if len(freq) != len(response):
        raise DataError(f"{source}: FRF {name!r} has {len(freq)} frequencies and "
                        f"{len(response)} values")
    if len(freq) < 3:
        raise DataError(f"{source}: FRF {name!r} has {len(freq)} lines; expected at least 3")
    if not (np.all(np.isfinite(freq)) and np.all(np.isfinite(response))):
        raise DataError(f"{source}: FRF {name!r} holds NaN or infinite values")
    if np.any(freq <= 0) or np.any(np.diff(freq) <= 0):
        raise DataError(f"{source}: FRF {name!r} frequencies are not positive and increasing")
    return FRFRecord(freq, (response * factor).astype(complex), source, estimator="from file",
                     provenance={"file": source, "format": "a UFF type-58 FRF, as read"})


_READERS = {".csv": _read_csv, ".lvm": _read_lvm, ".tdms": _read_tdms, ".uff": _read_uff,
            ".unv": _read_uff}


def read_record(path: str | Path, columns: Columns | None = None) -> TimeRecord | FRFRecord:
    """Read a measured record (time data, or an FRF from a UFF file)."""
    path = Path(path)
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        raise DataError(f"{path}: unknown data format; expected .csv, .tdms, .lvm or .uff/.unv")
    try:
        info = path.stat()
    except (FileNotFoundError, NotADirectoryError):
        raise DataError(f"{path}: no such data file") from None
    except OSError as exc:
        raise DataError(f"{str(path)[:80]}: cannot read the data file "
                        f"({exc.strerror or _reason(exc)})") from None
    if not stat.S_ISREG(info.st_mode):
        raise DataError(f"{path}: not a regular file; expected a data file")
    try:
        return reader(path, columns or Columns())
    except UnicodeDecodeError:
        raise DataError(f"{path}: not a text file") from None
    except OSError as exc:
        raise DataError(f"{path}: cannot read the data file ({exc.strerror or _reason(exc)})"
                        ) from None


# ---- quasi-static loops (fit-hysteresis): voltage and displacement, no time ----------

_LOOP_GUESSES = {"voltage": ("volt", "input", "drive"),
            "displacement": ("disp", "stroke", "position", "output")}
_LOOP_KINDS = {"voltage": ("voltage", "V"), "displacement": ("length", "um")}
#: Largest loop file ``read_loop`` reads, bytes (row by row: never all in memory).
MAX_LOOP_BYTES = 64 * 2**20
#: Most data rows of a loop (a quasi-static loop has a few thousand; the fit's time grows
#: with the samples times the operators: 200,000 x 64 take a few seconds).
MAX_LOOP_ROWS = 200_000


def _loop_column(headers: list[str], wanted: str | None, role: str, source: str) -> int:
    names = [_split_header(h)[0].strip().lower() for h in headers]
    if wanted is not None:
        for i, (h, n) in enumerate(zip(headers, names, strict=True)):
            if wanted.strip().lower() in (h.strip().lower(), n):
                return i
        raise DataError(f"{source}: no column {wanted[:60]!r} for the {role}; the columns "
                        f"are {', '.join(repr(h[:40]) for h in headers)}")
    for i, n in enumerate(names):
        if any(g in n for g in _LOOP_GUESSES[role]):
            return i
    raise DataError(f"{source}: cannot tell which column is the {role}; give "
                    f"--{role}-column (the columns are "
                    f"{', '.join(repr(h[:40]) for h in headers)})")


def read_loop(path: Path, voltage_column: str | None = None,
              displacement_column: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(voltage in V, displacement in m) of a loop CSV; a :class:`DataError` in one line
    for every way the file is unreadable or unusable.

    The file is read row by row (never whole into memory): at most :data:`MAX_LOOP_BYTES` and
    :data:`MAX_LOOP_ROWS` data rows, from a regular file only (a pipe or a device would block or
    never end).
    """
    source = str(path)
    try:
        info = path.stat()
        if not stat.S_ISREG(info.st_mode):
            what = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise DataError(f"{source}: {what}; expected a CSV loop file")
        if info.st_size > MAX_LOOP_BYTES:
            raise DataError(f"{source}: {info.st_size:,} bytes, larger than "
                            f"{MAX_LOOP_BYTES // 2**20} MiB; expected a quasi-static loop of a few "
                            "thousand rows")
        with open(path, newline="", encoding="utf-8") as fh:
            return _read_loop_rows(csv.reader(fh), source, voltage_column,
                                   displacement_column)
    except UnicodeDecodeError:
        raise DataError(f"{source}: not a UTF-8 text file; expected a CSV loop") from None
    except csv.Error as exc:
        raise DataError(f"{source}: not a readable CSV file ({str(exc)[:80]})") from None
    except OSError as exc:
        raise DataError(f"{source}: cannot read it ({exc.strerror or exc})") from None


def _read_loop_rows(reader, source: str, voltage_column: str | None,  # noqa: ANN001
                    displacement_column: str | None) -> tuple[np.ndarray, np.ndarray]:
    """The two columns of a loop from the rows of ``reader``, in SI."""


    header = next(reader, None)
    headers = [h.strip() for h in header] if header is not None else []
    rows = enumerate(reader, start=2)
    first = next(((n, r) for n, r in rows if any(c.strip() for c in r)), None)
    if not any(headers) or first is None:
        raise DataError(f"{source}: expected a header row and data rows, e.g. "
                        "'voltage [V],displacement [um]'")
    idx = {role: _loop_column(headers, wanted, role, source) for role, wanted in
           (("voltage", voltage_column), ("displacement", displacement_column))}
    if idx["voltage"] == idx["displacement"]:
        raise DataError(f"{source}: the column {headers[idx['voltage']][:40]!r} is chosen for "
                        "both the voltage and the displacement")
    factors = {}
    for role, i in idx.items():
        kind, example = _LOOP_KINDS[role]
        unit = _split_header(headers[i])[1]
        if not unit:
            raise DataError(f"{source}: the {role} column {headers[i][:40]!r} has no unit; "
                            f"write it in the header, e.g. '{role} [{example}]'")
        try:
            factors[role] = parse_unit(unit, kind,
                                       f"{source}: the {role} unit")
        except DesignError as exc:
            raise DataError(str(exc)) from None
    columns: dict[str, list[float]] = {"voltage": [], "displacement": []}
    for line, row in itertools.chain([first], rows):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(headers):
            raise DataError(f"{source}: line {line} has {len(row)} values; the header has "
                            f"{len(headers)} columns")
        if len(columns["voltage"]) >= MAX_LOOP_ROWS:
            raise DataError(f"{source}: more than {MAX_LOOP_ROWS:,} data rows; expected a "
                            "quasi-static loop of a few thousand rows (take every n-th sample)")
        for role, i in idx.items():
            try:
                x = float(row[i])
            except ValueError:
                raise DataError(f"{source}: line {line}: {row[i][:40]!r} is not a number "
                                f"(the {role})") from None
            if not math.isfinite(x):
                raise DataError(f"{source}: line {line}: the {role} {row[i][:40]!r} is not a "
                                "finite number")
            columns[role].append(x * factors[role])
    return np.array(columns["voltage"]), np.array(columns["displacement"])
