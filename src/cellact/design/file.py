"""Design files: TOML with a unit on every dimensional value, read into SI design objects.

The format is documented in ``docs/design-file.md``. Reading walks the field
specs of the design classes (:mod:`cellact.design.fields`), so every key, its
dimension and its range are checked in one place, and errors name the dotted
key path (``layer2.theta0``) that ``--set`` overrides use too.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import stat
import sys
import tomllib
from pathlib import Path
from typing import Any

import tomli_w

from cellact.design.chain import Chain, Design, Layer
from cellact.design.drive import Damping, Drive
from cellact.design.fields import MAX_COUNT, Spec, specs
from cellact.design.flexure import FlexureHinge
from cellact.design.hysteresis import StackHysteresis
from cellact.design.load import LOAD_KINDS
from cellact.design.lumped import LumpedUnit
from cellact.design.rhombus import RhombusLayer
from cellact.design.servo import Servo
from cellact.design.stack import PZTStack
from cellact.errors import DesignError, DesignFileError
from cellact.units import format_si, parse_quantity, quote_value

__all__ = [
    "load_design",
    "loads_design",
    "design_from_table",
    "design_to_table",
    "dumps_design",
    "save_design",
    "apply_overrides",
    "check_schema",
    "MAX_FILE_BYTES",
    "MAX_DEPTH",
    "MAX_KEY_PARTS",
    "MAX_TEXT_LENGTH",
    "MAX_NAME_LENGTH",
    "MAX_ITEMS",
    "MAX_SET_LENGTH",
]

#: Largest design file read, in bytes (a built-in design is about 3 kB); checked before
#: reading.
MAX_FILE_BYTES = 1_000_000
#: Deepest nesting of arrays and inline tables in a value, and of tables in the parsed file
#: (a design needs 3: ``[layer2.flexure]`` holds ``thickness``).
MAX_DEPTH = 8
#: Most parts of one dotted key (``layer2.flexure.thickness`` has 3).
MAX_KEY_PARTS = 8
#: Longest string value (a description, a compensator, a servo output), in characters.
MAX_TEXT_LENGTH = 10_000
#: Longest design name or reference, in characters.
MAX_NAME_LENGTH = 200
#: Most items in a list of quantities (``load.masses``).
MAX_ITEMS = 100_000
#: Longest ``--set KEY=VALUE`` override, in characters.
MAX_SET_LENGTH = 20_000

_LAYER_KEY = re.compile(r"^layer([1-9][0-9]{0,5})$")
_LAYER_KINDS: dict[str, type] = {"rhombus": RhombusLayer, "lumped": LumpedUnit}
_TOP_PARTS: dict[str, type] = {"stack": PZTStack, "chain": Chain, "drive": Drive,
                                "damping": Damping}
_TOP_KEYS = ("name", "description", "reference", *_TOP_PARTS)
_PART_TYPES: dict[tuple[type, str], type] = {
    (RhombusLayer, "flexure"): FlexureHinge,
    (RhombusLayer, "corner_flexure"): FlexureHinge,
    (PZTStack, "hysteresis"): StackHysteresis,
}


def load_design(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Design:
    """Read a design file, apply ``KEY=VALUE`` overrides, and return the design.

    Raises
    ------
    DesignFileError
        The file cannot be read or is not valid TOML.
    DesignError
        A value is missing, unknown, of the wrong dimension or out of range.
    """
    path = Path(path)
    name = _key(str(path))
    try:
        info = path.stat()
        if stat.S_ISDIR(info.st_mode):
            raise IsADirectoryError
        if not stat.S_ISREG(info.st_mode):  # a FIFO or a device: reading it may never end
            raise DesignFileError(f"{name}: not a regular file, expected a design file (.toml)")
        if info.st_size > MAX_FILE_BYTES:
            raise DesignFileError(f"{name}: {info.st_size} bytes; a design file is at most "
                                  f"{MAX_FILE_BYTES} bytes")
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:
            raise DesignFileError(f"{name}: more than {MAX_FILE_BYTES} bytes; a design file is "
                                  "smaller")
        text = data.decode("utf-8")
    except IsADirectoryError:
        raise DesignFileError(f"{name}: is a directory, expected a design file (.toml)") from None
    except FileNotFoundError:
        raise DesignFileError(f"{name}: no such design file") from None
    except UnicodeDecodeError as exc:
        raise DesignFileError(f"{name}: not a text file (expected UTF-8 TOML; byte "
                              f"{exc.start + 1} is not UTF-8)") from None
    except DesignFileError:
        raise
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise DesignFileError(f"{name}: cannot read the design file ({reason})") from None
    return loads_design(text, source=str(path), overrides=overrides)


def loads_design(text: str, source: str = "<string>",
                 overrides: list[str] | tuple[str, ...] = ()) -> Design:
    """Parse design TOML text; see :func:`load_design`."""
    if len(text) > MAX_FILE_BYTES:
        raise DesignFileError(f"{_key(source)}: {len(text)} characters; a design file is at "
                              f"most {MAX_FILE_BYTES} bytes")
    table = _parse_toml(text.removeprefix("\ufeff"), _key(source))
    return design_from_table(apply_overrides(table, overrides))


def _parse_toml(text: str, source: str) -> dict[str, Any]:
    """``tomllib.loads`` behind the nesting limits (it recurses into arrays and inline tables,
    and takes time quadratic in the parts of a dotted key), every error a cellact error."""
    _check_nesting(text, source)
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignFileError(f"{source}: not valid TOML: {exc}") from None
    except ValueError as exc:  # an integer past Python's digit limit, read by int()
        raise DesignFileError(f"{source}: not valid TOML: {_first_line(exc)}") from None
    except RecursionError:  # pragma: no cover - _check_nesting refuses this first
        raise DesignError(f"{source}: values nested too deep; at most {MAX_DEPTH} levels of "
                          "arrays and inline tables") from None
    _check_table_depth(table, source)
    return table


def _first_line(exc: BaseException) -> str:
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    if "integer string conversion" in text:
        return f"an integer of more than {sys.get_int_max_str_digits()} digits"
    return text[:200]


# Where the nesting scan stops in plain text: string openers, comments, brackets, and the
# characters inside, between or after keys.
_SCAN = re.compile(r"\"\"\"|'''|[\"'#\[\]{}.=,\n]")
_STRINGS = {
    '"""': re.compile(r'"""(?:[^"\\]|\\.|"(?!""))*"""', re.DOTALL),
    "'''": re.compile(r"'''.*?'''", re.DOTALL),
    '"': re.compile(r'"(?:[^"\\\n]|\\.)*"'),
    "'": re.compile(r"'[^'\n]*'"),
}


def _check_nesting(text: str, source: str, top_keys: bool = True) -> None:
    """Refuse TOML text whose arrays and inline tables nest deeper than :data:`MAX_DEPTH`, or
    with a dotted key of more than :data:`MAX_KEY_PARTS` parts, before ``tomllib`` reads it.

    A scan of the raw text that skips strings and comments: linear in its length, without
    recursion. An unterminated string ends the scan (``tomllib`` then says where it is).
    With ``top_keys`` false (a ``--set`` value, whose key is checked apart), dots count only
    inside brackets, so that a plain text value may hold any number of them.
    """
    depth = 0
    dots = 0
    pos = 0
    while True:
        m = _SCAN.search(text, pos)
        if m is None:
            return
        tok = m.group()
        pos = m.end()
        if tok in _STRINGS:
            string = _STRINGS[tok].match(text, m.start())
            if string is None:
                return
            pos = string.end()
        elif tok == "#":
            pos = text.find("\n", pos)
            if pos < 0:
                return
        elif tok in "[{":
            depth += 1
            dots = 0
            if depth > MAX_DEPTH:
                line = text.count("\n", 0, m.start()) + 1
                raise DesignError(f"{source}: line {line}: arrays or inline tables nested deeper "
                                  f"than {MAX_DEPTH} levels; a design file needs at most 2")
        elif tok in "]}":
            depth = max(0, depth - 1)
            dots = 0
        elif tok == ".":
            dots += top_keys or depth > 0
            if dots >= MAX_KEY_PARTS:
                line = text.count("\n", 0, m.start()) + 1
                raise DesignError(f"{source}: line {line}: a dotted key of more than "
                                  f"{MAX_KEY_PARTS} parts; a design key has at most 3 "
                                  "(layer2.flexure.thickness)")
        else:  # "=", ",", a new line: a key ends, or the next one starts
            dots = 0


def _check_table_depth(table: dict[str, Any], source: str) -> None:
    """Refuse a parsed table nested deeper than :data:`MAX_DEPTH` (walked without recursion)."""
    stack: list[tuple[Any, int, str]] = [(table, 0, "")]
    while stack:
        node, depth, where = stack.pop()
        if depth > MAX_DEPTH:
            raise DesignError(f"{_key(where)}: tables or arrays nested deeper than {MAX_DEPTH} "
                              f"levels in {source}")
        if isinstance(node, dict):
            stack += [(v, depth + 1, f"{where}.{k}" if where else str(k)) for k, v in node.items()]
        elif isinstance(node, list):
            stack += [(v, depth + 1, f"{where}[{i}]") for i, v in enumerate(node)]


def apply_overrides(table: dict[str, Any],
                    overrides: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """Return a copy of a parsed design table with ``KEY=VALUE`` overrides applied.

    ``KEY`` is a dotted path (``layer2.theta0``, ``chain.units``). ``VALUE`` is read
    as a TOML value (``3``, ``"6 deg"``); text that is not valid TOML is taken as a
    string, so ``layer2.theta0=6 deg`` needs no quotes.
    """
    out = _deep_copy(table)
    for item in overrides:
        if not isinstance(item, str):
            raise DesignError(f"--set {quote_value(item)}: expected KEY=VALUE text")
        if len(item) > MAX_SET_LENGTH:
            raise DesignError(f"--set {quote_value(item)}: longer than {MAX_SET_LENGTH} "
                              "characters")
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise DesignError(f"--set {quote_value(item)}: expected KEY=VALUE, e.g. "
                              "chain.units=3")
        parts = [p.strip() for p in key.split(".")]
        if len(parts) > MAX_KEY_PARTS:
            raise DesignError(f"--set {_key(key)}: a key of {len(parts)} parts; a design key has "
                              "at most 3 (layer2.flexure.thickness)")
        if not all(parts):
            raise DesignError(f"--set {_key(key)}: an empty part in the key; expected a dotted "
                              "path such as layer2.theta0")
        value = _toml_value(raw.strip(), key)
        node = out
        for i, name in enumerate(parts[:-1]):
            child = node.setdefault(name, {})
            if not isinstance(child, dict):
                where = ".".join(parts[: i + 1])
                raise DesignError(f"--set {_key(key)}: {_key(where)} is a value, not a table")
            node = child
        node[parts[-1]] = value
    return out


def _toml_value(raw: str, key: str = "value") -> Any:
    """``raw`` read as one TOML value, or the text itself when it is not one."""
    _check_nesting(f"v = {raw}", f"--set {_key(key)}", top_keys=False)
    try:
        table = tomllib.loads(f"v = {raw}")
    except ValueError:  # not TOML (TOMLDecodeError), or an integer too long for int()
        return raw
    except RecursionError:  # pragma: no cover - _check_nesting refuses this first
        raise DesignError(f"--set {_key(key)}: the value is nested too deep") from None
    if set(table) != {"v"}:  # "1\nx = 2": more than one value
        return raw
    return table["v"]


def _key(path: str) -> str:
    """A key path (or a file name) as said in an error: cut to 80 characters."""
    return path if len(path) <= 80 else f"{path[:80]}… ({len(path)} characters)"


def _deep_copy(table: dict[str, Any]) -> dict[str, Any]:
    """A copy of ``table`` and of the tables in it (walked without recursion)."""
    out: dict[str, Any] = {}
    stack = [(table, out)]
    while stack:
        src, dst = stack.pop()
        for k, v in src.items():
            if isinstance(v, dict):
                dst[k] = {}
                stack.append((v, dst[k]))
            else:
                dst[k] = v
    return out


def check_schema(table: dict[str, Any]) -> None:
    """Check the type of every value of a design table against the field its key names,
    before any code reads it: a string, a number, a whole number, a table or a list where the
    field holds one, counts and numbers in range of what can be represented, strings and lists
    not too long.

    Keys that name no field are left to :func:`design_from_table`, which lists the known ones.

    Raises
    ------
    DesignError
        Naming the key, the value (shortened) and what was expected, e.g.
        ``"layer2.kind = ['a']: expected a string, 'rhombus' or 'lumped'"``.
    """
    if not isinstance(table, dict):
        raise DesignError(f"the design = {quote_value(table)}: expected a table")
    for key, value in table.items():
        if key in _TOP_TEXT:
            _check_text(key, value, _TOP_TEXT[key])
        elif key in _TOP_PARTS:
            _check_part(_TOP_PARTS[key], _table(value, key), key)
        elif _LAYER_KEY.match(key):
            sub = _table(value, key)
            kind = _check_kind(f"{key}.kind", sub.get("kind", "rhombus"), tuple(_LAYER_KINDS),
                               False)
            _check_part(_LAYER_KINDS[kind], sub, key)
        elif key == "load":
            sub = _table(value, key)
            if "kind" not in sub:
                raise DesignError("load.kind: missing; expected one of "
                                  f"{', '.join(map(repr, LOAD_KINDS))}")
            kind = _check_kind("load.kind", sub["kind"], tuple(LOAD_KINDS))
            _check_part(LOAD_KINDS[kind], sub, key)
        elif key == "servo":
            _check_part(Servo, _table(value, key), key)


#: The top-level strings and their longest length.
_TOP_TEXT = {"name": MAX_NAME_LENGTH, "description": MAX_TEXT_LENGTH,
             "reference": MAX_NAME_LENGTH}


def _check_text(where: str, raw: Any, limit: int = MAX_TEXT_LENGTH) -> None:
    if not isinstance(raw, str):
        raise DesignError(f"{_key(where)} = {quote_value(raw)}: expected a string")
    if len(raw) > limit:
        raise DesignError(f"{_key(where)} = {quote_value(raw)}: expected a string of at most "
                          f"{limit} characters")
    if where == "name" and not raw.strip():
        raise DesignError(f"name = {quote_value(raw)}: expected a name that is not empty")


def _check_kind(where: str, raw: Any, kinds: tuple[str, ...], one_of: bool = True) -> str:
    """``raw`` when it is one of the words ``kinds``; said as "one of 'a', 'b'" or, without
    ``one_of``, as "'a' or 'b'"."""
    words = (f"one of {', '.join(map(repr, kinds))}" if one_of
             else " or ".join(map(repr, kinds)))
    if not isinstance(raw, str):
        raise DesignError(f"{where} = {quote_value(raw)}: expected a string, {words}")
    if raw not in kinds:
        raise DesignError(f"{where} = {quote_value(raw)}: expected {words}")
    return raw


def _check_part(cls: type, table: dict[str, Any], path: str) -> None:
    """The types of the values of one design object's table (see :func:`check_schema`)."""
    alternate: dict[str, Any] = getattr(cls, "alternate", {})
    fields = {**specs(cls), **alternate.get("keys", {})}
    for name, raw in table.items():
        spec = fields.get(name)
        if spec is None:  # "kind", checked by the caller, or an unknown key
            continue
        where = f"{path}.{name}"
        if spec.role == "part":
            _check_part(_PART_TYPES[(cls, name)], _table(raw, where), where)
        else:
            _check_type(spec, raw, where)


def _check_list(raw: Any, shown: str, where: str, what: str) -> None:
    """A non-empty list of at most :data:`MAX_ITEMS` items (of ``what``, as said)."""
    if not isinstance(raw, list) or not raw:
        raise DesignError(f"{shown}: expected a list of {what}")
    if len(raw) > MAX_ITEMS:
        raise DesignError(f"{_key(where)}: {len(raw)} values; expected at most {MAX_ITEMS}")


def _check_plain_number(raw: Any, shown: str) -> None:
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise DesignError(f"{shown}: expected a number without a unit")
    if not math.isfinite(raw) if isinstance(raw, float) else abs(raw) > 10**300:
        raise DesignError(f"{shown}: expected a finite number without a unit")


def _check_type(spec: Spec, raw: Any, where: str) -> None:
    """The type (and representable size) of one value; no unit is read here."""
    shown = f"{_key(where)} = {quote_value(raw)}"
    if spec.role == "quantity":
        assert spec.kind is not None
        if not isinstance(raw, str):
            parse_quantity(raw, spec.kind, _key(where))  # refuses it: says what is expected
    elif spec.role == "quantities":
        assert spec.kind is not None
        _check_list(raw, shown, where, 'quantities with units, e.g. ["1 g", "2 g"]')
        for i, item in enumerate(raw):
            if not isinstance(item, str):
                parse_quantity(item, spec.kind, f"{_key(where)}[{i}]")
    elif spec.role == "count":
        if isinstance(raw, bool) or not isinstance(raw, int) or raw < 1:
            raise DesignError(f"{shown}: expected a positive whole number")
        if raw > MAX_COUNT:
            raise DesignError(f"{shown}: expected a positive whole number of at most "
                              f"{MAX_COUNT}")
    elif spec.role == "number":
        _check_plain_number(raw, shown)
    elif spec.role == "numbers":
        _check_list(raw, shown, where, "numbers without units, e.g. [0.01, 0.02]")
        for i, item in enumerate(raw):
            _check_plain_number(item, f"{_key(where)}[{i}] = {quote_value(item)}")
    elif spec.role == "text":
        _check_text(where, raw)
    elif spec.role == "choice":
        _check_kind(_key(where), raw, spec.choices)


def design_from_table(table: dict[str, Any]) -> Design:
    """Build a :class:`Design` from a parsed TOML table (values with unit strings).

    The types of all values are checked first (:func:`check_schema`), then their units and
    ranges, field by field.
    """
    check_schema(table)
    layer_keys = {int(m.group(1)): k for k in table if (m := _LAYER_KEY.match(k))}
    known = [*_TOP_KEYS, "load", "servo", *(f"layer{n}" for n in range(1, len(layer_keys) + 2))]
    for key in table:
        if key not in _TOP_KEYS and key not in ("load", "servo") and \
                key not in layer_keys.values():
            raise DesignError(_unknown(key, key, known))
    if not layer_keys:
        raise DesignError("layer1: missing; a design needs at least one layer table [layer1]")
    for n in range(1, max(layer_keys) + 1):
        if n not in layer_keys:
            raise DesignError(f"layer{n}: missing; layers are numbered from 1 without gaps "
                              f"(found {', '.join(layer_keys[k] for k in sorted(layer_keys))})")
    name = table.get("name", "unnamed design")
    description = table.get("description", "")
    reference = table.get("reference", "")
    for key, value in (("name", name), ("description", description), ("reference", reference)):
        if not isinstance(value, str):  # pragma: no cover - check_schema refuses it first
            raise DesignError(f"{key} = {quote_value(value)}: expected a string")
    if "stack" not in table:
        raise DesignError("stack: missing; a design needs a [stack] table")
    parts = {key: _read(cls, _table(table.get(key, {}), key), key)
             for key, cls in _TOP_PARTS.items()}
    layers: list[Layer] = []
    for n in sorted(layer_keys):
        path = f"layer{n}"
        sub = dict(_table(table[path], path))
        kind = sub.pop("kind", "rhombus")
        kind = _check_kind(f"{path}.kind", kind, tuple(_LAYER_KINDS), False)
        layers.append(_read(_LAYER_KINDS[kind], sub, path))
    load = None
    if "load" in table:
        sub = dict(_table(table["load"], "load"))
        kind = _check_kind("load.kind", sub.pop("kind", None), tuple(LOAD_KINDS))
        load = _read(LOAD_KINDS[kind], sub, "load")
    servo = None if "servo" not in table else _read(Servo, _table(table["servo"], "servo"),
                                                    "servo")
    try:
        return Design(name=name, description=description, reference=reference,
                      layers=tuple(layers), load=load, servo=servo, **parts)
    except DesignError:
        raise
    except (TypeError, ValueError) as exc:  # pragma: no cover - guards the boundary
        raise DesignError(str(exc)) from None


def _table(value: Any, path: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise DesignError(f"{_key(path)} = {quote_value(value)}: expected a table "
                          f"[{_key(path)}]")
    return value


def _unknown(path: str, key: str, known: list[str]) -> str:
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    hint = f"; did you mean '{close[0]}'?" if close else f"; expected one of: {', '.join(known)}"
    return f"{_key(path)}: unknown key{hint}"


def _read(cls: type, table: dict[str, Any], path: str) -> Any:
    fields = specs(cls)
    alternate: dict[str, Any] = getattr(cls, "alternate", {})
    alt_keys: dict[str, Spec] = alternate.get("keys", {})
    use_alternate = any(k in table for k in alt_keys)
    if use_alternate:
        fields = {k: s for k, s in fields.items() if k not in alternate["replaces"]}
        for k in alternate["replaces"]:
            if k in table:
                alt = next(iter(alt_keys))
                raise DesignError(f"{path}.{k}: give either {k} or {alt}, not both")
        fields = {**fields, **alt_keys}
    known = list(fields) + [k for k in alt_keys if not use_alternate]
    for key in table:
        if key not in fields:
            raise DesignError(_unknown(f"{path}.{key}", key, known))
    values: dict[str, Any] = {}
    required = _required(cls)
    for name, spec in fields.items():
        where = f"{path}.{name}"
        if name not in table:
            if name in required or name in alt_keys:
                raise DesignError(f"{where}: missing ({spec.doc})")
            continue
        values[name] = _read_value(cls, name, spec, table[name], where)
    build = getattr(cls, alternate["build"]) if use_alternate else cls
    try:
        return build(**values)
    except DesignError as exc:
        message = str(exc)
        raise DesignError(f"{path}.{message}") from None


def _required(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}


def _read_value(cls: type, name: str, spec: Spec, raw: Any, where: str) -> Any:
    if spec.role == "part":
        return _read(_PART_TYPES[(cls, name)], _table(raw, where), where)
    _check_type(spec, raw, where)  # done by check_schema already; cheap, and keeps this safe
    if spec.role == "quantity":
        assert spec.kind is not None
        return parse_quantity(raw, spec.kind, where)
    if spec.role == "quantities":
        assert spec.kind is not None
        return tuple(parse_quantity(item, spec.kind, f"{where}[{i}]")
                     for i, item in enumerate(raw))
    if spec.role == "number":
        return float(raw)
    if spec.role == "numbers":
        return tuple(float(item) for item in raw)
    return raw  # a count, a text or a choice, checked whole by _check_type


def design_to_table(design: Design) -> dict[str, Any]:
    """The TOML table of a design, every quantity written with its unit."""
    table: dict[str, Any] = {"name": design.name}
    if design.description:
        table["description"] = design.description
    if design.reference:
        table["reference"] = design.reference
    table["stack"] = _write(design.stack)
    for k, layer in enumerate(design.layers, start=1):
        table[f"layer{k}"] = {"kind": layer.kind, **_write(layer)}
    for key in ("chain", "drive", "damping"):
        table[key] = _write(getattr(design, key))
    if design.load is not None:
        table["load"] = {"kind": design.load.kind, **_write(design.load)}
    if design.servo is not None:
        table["servo"] = _write(design.servo)
    return table


def _write(obj: Any) -> dict[str, Any]:
    """The table of one design object; values equal to their default are left out."""
    out: dict[str, Any] = {}
    parts: dict[str, Any] = {}
    defaults = {f.name: f.default for f in dataclasses.fields(obj)}
    for name, spec in specs(type(obj)).items():
        value = getattr(obj, name)
        if value is None or value == defaults.get(name):
            continue
        if spec.role == "quantity":
            assert spec.kind is not None
            out[name] = format_si(value, spec.kind)
        elif spec.role == "quantities":
            assert spec.kind is not None
            out[name] = [format_si(v, spec.kind) for v in value]
        elif spec.role == "part":
            parts[name] = _write(value)
        elif spec.role == "numbers":
            out[name] = list(value)
        else:
            out[name] = value
    return {**out, **parts}


def dumps_design(design: Design) -> str:
    """The design as TOML text."""
    return tomli_w.dumps(design_to_table(design))


def save_design(design: Design, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write a design file; refuses to replace an existing file unless ``overwrite``."""
    path = Path(path)
    if path.exists() and not overwrite:
        raise DesignFileError(f"{path}: exists already; choose a new file name")
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(dumps_design(design), encoding="utf-8")
    tmp.replace(path)
    return path
