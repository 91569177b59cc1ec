"""Design files: TOML with a unit on every dimensional value, read into SI design objects.

The format is documented in ``docs/design-file.md``. Reading walks the field
specs of the design classes (:mod:`cellact.design.fields`), so every key, its
dimension and its range are checked in one place, and errors name the dotted
key path (``layer2.theta0``) that ``--set`` overrides use too.
"""

from __future__ import annotations

import dataclasses
import difflib
import re
import tomllib
from pathlib import Path
from typing import Any

import tomli_w

from cellact.design.chain import Chain, Design, Layer
from cellact.design.drive import Damping, Drive
from cellact.design.fields import Spec, specs
from cellact.design.flexure import FlexureHinge
from cellact.design.load import LOAD_KINDS
from cellact.design.lumped import LumpedUnit
from cellact.design.rhombus import RhombusLayer
from cellact.design.servo import Servo
from cellact.design.stack import PZTStack
from cellact.errors import DesignError, DesignFileError
from cellact.units import format_si, parse_quantity

__all__ = [
    "load_design",
    "loads_design",
    "design_from_table",
    "design_to_table",
    "dumps_design",
    "save_design",
    "apply_overrides",
]

_LAYER_KEY = re.compile(r"^layer([1-9][0-9]*)$")
_LAYER_KINDS: dict[str, type] = {"rhombus": RhombusLayer, "lumped": LumpedUnit}
_TOP_PARTS: dict[str, type] = {"stack": PZTStack, "chain": Chain, "drive": Drive,
                                "damping": Damping}
_TOP_KEYS = ("name", "description", "reference", *_TOP_PARTS)
_PART_TYPES: dict[tuple[type, str], type] = {
    (RhombusLayer, "flexure"): FlexureHinge,
    (RhombusLayer, "corner_flexure"): FlexureHinge,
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
    try:
        text = path.read_text(encoding="utf-8")
    except IsADirectoryError:
        raise DesignFileError(f"{path}: is a directory, expected a design file (.toml)") from None
    except FileNotFoundError:
        raise DesignFileError(f"{path}: no such design file") from None
    except UnicodeDecodeError:
        raise DesignFileError(f"{path}: not a text file (expected UTF-8 TOML)") from None
    except OSError as exc:
        raise DesignFileError(f"{path}: cannot read the design file ({exc.strerror})") from None
    return loads_design(text, source=str(path), overrides=overrides)


def loads_design(text: str, source: str = "<string>",
                 overrides: list[str] | tuple[str, ...] = ()) -> Design:
    """Parse design TOML text; see :func:`load_design`."""
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignFileError(f"{source}: not valid TOML: {exc}") from None
    return design_from_table(apply_overrides(table, overrides))


def apply_overrides(table: dict[str, Any],
                    overrides: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """Return a copy of a parsed design table with ``KEY=VALUE`` overrides applied.

    ``KEY`` is a dotted path (``layer2.theta0``, ``chain.units``). ``VALUE`` is read
    as a TOML value (``3``, ``"6 deg"``); text that is not valid TOML is taken as a
    string, so ``layer2.theta0=6 deg`` needs no quotes.
    """
    out = _deep_copy(table)
    for item in overrides:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise DesignError(f"--set {item!r}: expected KEY=VALUE, e.g. chain.units=3")
        value = _toml_value(raw.strip())
        parts = key.split(".")
        node = out
        for i, name in enumerate(parts[:-1]):
            child = node.setdefault(name, {})
            if not isinstance(child, dict):
                where = ".".join(parts[: i + 1])
                raise DesignError(f"--set {key}: {where} is a value, not a table")
            node = child
        node[parts[-1]] = value
    return out


def _toml_value(raw: str) -> Any:
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except ValueError:  # not TOML (TOMLDecodeError), or an integer too long for int()
        return raw


def _deep_copy(table: dict[str, Any]) -> dict[str, Any]:
    return {k: _deep_copy(v) if isinstance(v, dict) else v for k, v in table.items()}


def design_from_table(table: dict[str, Any]) -> Design:
    """Build a :class:`Design` from a parsed TOML table (values with unit strings)."""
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
        if not isinstance(value, str):
            raise DesignError(f"{key} = {value!r}: expected a string")
    if "stack" not in table:
        raise DesignError("stack: missing; a design needs a [stack] table")
    parts = {key: _read(cls, _table(table.get(key, {}), key), key)
             for key, cls in _TOP_PARTS.items()}
    layers: list[Layer] = []
    for n in sorted(layer_keys):
        path = f"layer{n}"
        sub = dict(_table(table[path], path))
        kind = sub.pop("kind", "rhombus")
        if kind not in _LAYER_KINDS:
            raise DesignError(f"{path}.kind = {kind!r}: expected 'rhombus' or 'lumped'")
        layers.append(_read(_LAYER_KINDS[kind], sub, path))
    load = None
    if "load" in table:
        sub = dict(_table(table["load"], "load"))
        kind = sub.pop("kind", None)
        if kind not in LOAD_KINDS:
            raise DesignError(f"load.kind = {kind!r}: expected one of "
                              f"{', '.join(map(repr, LOAD_KINDS))}")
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
        raise DesignError(f"{path} = {value!r}: expected a table [{path}]")
    return value


def _unknown(path: str, key: str, known: list[str]) -> str:
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    hint = f"; did you mean '{close[0]}'?" if close else f"; expected one of: {', '.join(known)}"
    return f"{path}: unknown key{hint}"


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
    if spec.role == "quantity":
        assert spec.kind is not None
        return parse_quantity(raw, spec.kind, where)
    if spec.role == "count":
        if isinstance(raw, bool) or not isinstance(raw, int) or raw < 1:
            raise DesignError(f"{where} = {raw!r}: expected a positive whole number")
        return raw
    if spec.role == "quantities":
        assert spec.kind is not None
        if not isinstance(raw, list) or not raw:
            raise DesignError(f"{where} = {raw!r}: expected a list of quantities with units, "
                              'e.g. ["1 g", "2 g"]')
        return tuple(parse_quantity(item, spec.kind, f"{where}[{i}]")
                     for i, item in enumerate(raw))
    if spec.role == "number":
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise DesignError(f"{where} = {raw!r}: expected a number without a unit")
        return float(raw)
    if spec.role == "text":
        if not isinstance(raw, str):
            raise DesignError(f"{where} = {raw!r}: expected a string")
        return raw
    if spec.role == "choice":
        if raw not in spec.choices:
            raise DesignError(f"{where} = {raw!r}: expected one of "
                              f"{', '.join(map(repr, spec.choices))}")
        return raw
    part_type = _PART_TYPES[(cls, name)]
    return _read(part_type, _table(raw, where), where)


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
