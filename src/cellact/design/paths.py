"""Design values by dotted key path (``layer2.flexure.thickness``, ``load.wing_mass``).

The same paths as the design file and ``--set``. Changing a value goes through the file
boundary (:func:`cellact.design.file.design_from_table`), so every change is checked.

Short names (``k_x``, ``theta0``, ``damping_ratio``, ``force_per_volt``) are resolved here,
by :func:`resolve_key`, for every command that takes keys (``--set``, ``--fit``,
``--free``, ``--vary``, ``--bounds``): a layer's value means the outermost layer's.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from typing import Any

from cellact.design.chain import Design
from cellact.design.fields import Spec, specs
from cellact.design.file import apply_overrides, design_from_table, design_to_table
from cellact.errors import DesignError
from cellact.units import format_si

__all__ = ["field_at", "with_values", "with_values_overrides", "element_of", "element_override",
           "resolve_key", "resolve_parameter", "value_keys",
           "LAYER_SHORT_NAMES", "ALIASES"]

#: Short names of the outermost layer's values: ``k_x`` is ``layer{depth}.k_x``.
LAYER_SHORT_NAMES = ("k_x", "k_y", "suspended_mass", "theta0", "oblique_link_mass",
                     "side_link_mass", "output_link_mass", "oblique_link_inertia")
#: Other short names and the key paths they stand for.
ALIASES = {"damping_ratio": "damping.ratio", "zeta": "damping.ratio",
           "force_per_volt": "drive.force_per_volt", "f0": "drive.force_per_volt"}
#: ``zeta_K``: the damping ratio of mode K (1, 2, ...), ``damping.mode_ratios[K-1]``.
_MODE_RATIO = re.compile(r"^zeta_([1-9][0-9]{0,3})$")
#: An element of a list value: ``damping.mode_ratios[0]`` (from 0, as in error messages).
_ELEMENT = re.compile(r"^(?P<name>[A-Za-z_][A-Za-z0-9_]*)\[(?P<index>[0-9]{1,4})\]$")
_TOP_TABLES = ("stack", "chain", "drive", "damping", "load")


def _value_names(obj: Any) -> list[str]:
    return [k for k, s in specs(type(obj)).items() if s.role != "part"]


def value_keys(design: Design) -> list[str]:
    """Every value's key path in ``design`` (``layer2.k_x``, ``layer2.flexure.thickness``,
    ``chain.units``, ...), in file order."""
    keys: list[str] = []

    def walk(obj: Any, prefix: str) -> None:
        for name, spec in specs(type(obj)).items():
            if spec.role == "part":
                child = getattr(obj, name)
                if child is not None and hasattr(child, "__dataclass_fields__"):
                    walk(child, f"{prefix}{name}.")
            else:
                keys.append(f"{prefix}{name}")

    for i, layer in enumerate(design.layers, start=1):
        walk(layer, f"layer{i}.")
    for name in _TOP_TABLES:
        obj = getattr(design, name, None)
        if obj is not None:
            walk(obj, f"{name}.")
    return keys


def _short_names(design: Design) -> list[str]:
    outer = set(_value_names(design.layers[-1]))
    return [n for n in LAYER_SHORT_NAMES if n in outer] + list(ALIASES) + ["zeta_1, zeta_2, ..."]


def _design_level_hint(design: Design) -> str:
    tables = [f"layer1..layer{design.depth}" if design.depth > 1 else "layer1"]
    tables += [n for n in _TOP_TABLES if getattr(design, n, None) is not None]
    return (f"a key path in {', '.join(tables)} (e.g. layer{design.depth}.k_x, chain.units) "
            f"or a short name: {', '.join(_short_names(design))}")


def resolve_key(design: Design, name: str, option: str = "") -> str:
    """The full key path of ``name``: a key path, or a short name (``k_x`` is the outermost
    layer's ``layer{depth}.k_x``; ``damping_ratio``/``zeta`` is ``damping.ratio``;
    ``force_per_volt``/``f0`` is ``drive.force_per_volt``).

    Raises
    ------
    DesignError
        When ``name`` names no value of ``design``; the message lists the valid ones.
    """
    key = name.strip()
    if key in LAYER_SHORT_NAMES and key in _value_names(design.layers[-1]):
        key = f"layer{design.depth}.{key}"
    elif key in ALIASES:
        key = ALIASES[key]
    elif m := _MODE_RATIO.match(key):
        key = f"damping.mode_ratios[{int(m.group(1)) - 1}]"
    try:
        field_at(design, key)
    except DesignError as exc:
        if option:
            raise DesignError(f"{option} {exc}") from None
        raise
    return key


def resolve_parameter(design: Design, name: str, option: str = "--fit") -> str:
    """:func:`resolve_key` for a value that can be fitted or tuned: a quantity or a number.

    >>> from cellact import designs
    >>> resolve_parameter(designs.paper_prototype(), "k_x")
    'layer2.k_x'
    """
    key = resolve_key(design, name, option)
    _, spec = field_at(design, key)
    if spec.role not in ("quantity", "number"):
        raise DesignError(f"{option} {name}: expected a numeric design value (a quantity or a "
                          "number)")
    return key


def field_at(design: Design, key: str) -> tuple[Any, Spec]:
    """The SI value and the spec of a design field.

    Raises
    ------
    DesignError
        When the path names no value field of this design.
    """
    parts = key.split(".")
    if not key or not all(parts):
        raise DesignError(f"{key!r}: not a value of the design (expected "
                          f"{_design_level_hint(design)})")
    obj: Any = design
    for i, name in enumerate(parts):
        if i == 0 and name.startswith("layer") and name[5:].isdigit():
            index = int(name[5:])
            if not 1 <= index <= design.depth:
                raise DesignError(f"{key}: the design has no {name}")
            obj = design.layers[index - 1]
            continue
        if i == 0 and name in _TOP_TABLES and len(parts) == 1:
            table = getattr(design, name, None)
            if table is None:
                raise DesignError(f"{key}: the design has no [{name}] table")
            raise DesignError(f"{key}: a table of the design, not a value (expected one of "
                              f"{', '.join(f'{key}.{n}' for n in _value_names(table))})")
        if i == 0 and name not in _TOP_TABLES:
            raise DesignError(f"{key}: not a value of the design (expected "
                              f"{_design_level_hint(design)})")
        if obj is None or not hasattr(obj, "__dataclass_fields__"):
            raise DesignError(f"{key}: {'.'.join(parts[:i])} has no fields")
        fields = specs(type(obj))
        element = _ELEMENT.match(name) if i == len(parts) - 1 else None
        if element and fields.get(element.group("name"), None) is not None \
                and fields[element.group("name")].role == "numbers":
            return _element(obj, element.group("name"), int(element.group("index")),
                            fields[element.group("name")])
        if i == len(parts) - 1:
            if name not in fields or fields[name].role == "part":
                where = ".".join(parts[:i])
                raise DesignError(f"{key}: not a value of the design (expected one of "
                                  f"{', '.join(f'{where}.{n}' for n in _value_names(obj))})")
            return getattr(obj, name), fields[name]
        if i == 0 and name in _TOP_TABLES:
            obj = getattr(design, name)
            if obj is None:
                raise DesignError(f"{key}: the design has no [{name}] table")
            continue
        if name not in fields or fields[name].role != "part":
            raise DesignError(f"{key}: {name} is not a table of the design")
        obj = getattr(obj, name)
    names = _value_names(obj) if hasattr(obj, "__dataclass_fields__") else []
    raise DesignError(f"{key}: a table of the design, not a value (expected one of "
                      f"{', '.join(f'{key}.{n}' for n in names)})")


def _element(obj: Any, name: str, index: int, spec: Spec) -> tuple[float, Spec]:
    """Element ``index`` of the number list ``name`` of ``obj``, as a number field: past the
    list's end, the value that stands for it (:func:`_filled`)."""
    values = _filled(obj, name, index + 1)
    return values[index], dataclasses.replace(spec, role="number")


def element_of(design: Design, key: str) -> tuple[str, int] | None:
    """(list path, index) when ``key`` names an element of a number list of ``design``
    (``damping.mode_ratios[1]``); None for any other key. The key is checked."""
    table, _, last = key.rpartition(".")
    element = _ELEMENT.match(last)
    if element is None:
        return None
    field_at(design, key)  # checks the path and the list
    return f"{table}.{element.group('name')}", int(element.group("index"))


def element_override(design: Design, key: str, value: float) -> str:
    """The ``--set`` item that gives the list element ``key`` of ``design`` the ``value``:
    the whole list, ``damping.mode_ratios=[0.01, 0.03]`` (the elements before it as they
    stand for, :func:`_filled`)."""
    return with_values_overrides(design, {key: value})[0]


def _table_at(design: Design, path: str) -> Any:
    """The design object at a table path (``damping``, ``layer2.flexure``)."""
    obj: Any = design
    for i, name in enumerate(path.split(".")):
        if i == 0 and name.startswith("layer") and name[5:].isdigit():
            obj = design.layers[int(name[5:]) - 1]
        else:
            obj = getattr(obj, name)
    return obj


def _filled(obj: Any, name: str, count: int) -> tuple[float, ...]:
    """The number list ``name`` of ``obj`` with at least ``count`` elements: past its end,
    the value of the field its spec names as ``fill`` (a damping's ``mode_ratios``
    continue with its ``ratio``)."""
    values = tuple(getattr(obj, name) or ())
    fill = specs(type(obj))[name].fill
    if count > len(values) and not fill:
        raise DesignError(f"{name}[{count - 1}]: the list has {len(values)} element(s)")
    return values + (getattr(obj, fill),) * max(0, count - len(values)) if fill else values


def with_values(design: Design, values: Mapping[str, float | int]) -> Design:
    """The design with fields set to new SI values (checked like a design file); a key may
    name an element of a number list (``damping.mode_ratios[1]``)."""
    return design_from_table(apply_overrides(design_to_table(design),
                                             with_values_overrides(design, values)))


def with_values_overrides(design: Design, values: Mapping[str, float | int]) -> list[str]:
    """The ``KEY=VALUE`` overrides that set fields of ``design`` to new SI values."""
    overrides = []
    lists: dict[str, list[float]] = {}
    for key, value in values.items():
        element = element_of(design, key)
        if element is not None:
            path, index = element
            if path not in lists:
                table, _, name = path.rpartition(".")
                lists[path] = list(_filled(_table_at(design, table), name, index + 1))
            lists[path] += lists[path][-1:] * (index + 1 - len(lists[path]))
            lists[path][index] = float(value)
            continue
        _, spec = field_at(design, key)
        if spec.role == "quantity":
            assert spec.kind is not None
            overrides.append(f'{key}="{format_si(float(value), spec.kind)}"')
        elif spec.role == "count":
            if float(value) != int(round(float(value))):
                raise DesignError(f"{key} = {value!r}: expected a positive whole number")
            overrides.append(f"{key}={int(round(float(value)))}")
        elif spec.role == "number":
            overrides.append(f"{key}={float(value)!r}")
        else:
            raise DesignError(f"{key}: only numeric values can be varied")
    overrides += [f"{path}=[{', '.join(repr(v) for v in items)}]"
                  for path, items in lists.items()]
    return overrides
