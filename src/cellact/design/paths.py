"""Design values by dotted key path (``layer2.flexure.thickness``, ``load.wing_mass``).

The same paths as the design file and ``--set``. Changing a value goes through the file
boundary (:func:`cellact.design.file.design_from_table`), so every change is checked.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cellact.design.chain import Design
from cellact.design.fields import Spec, specs
from cellact.design.file import apply_overrides, design_from_table, design_to_table
from cellact.errors import DesignError
from cellact.units import format_si

__all__ = ["field_at", "with_values"]


def field_at(design: Design, key: str) -> tuple[Any, Spec]:
    """The SI value and the spec of a design field.

    Raises
    ------
    DesignError
        When the path names no value field of this design.
    """
    parts = key.split(".")
    obj: Any = design
    for i, name in enumerate(parts):
        if i == 0 and name.startswith("layer") and name[5:].isdigit():
            index = int(name[5:])
            if not 1 <= index <= design.depth:
                raise DesignError(f"{key}: the design has no {name}")
            obj = design.layers[index - 1]
            continue
        if obj is None or not hasattr(obj, "__dataclass_fields__"):
            raise DesignError(f"{key}: {'.'.join(parts[:i])} has no fields")
        fields = specs(type(obj))
        if i == len(parts) - 1:
            if name not in fields or fields[name].role == "part":
                raise DesignError(f"{key}: not a value of the design (expected one of "
                                  f"{', '.join(k for k, s in fields.items() if s.role != 'part')})")
            return getattr(obj, name), fields[name]
        if i == 0 and name in ("stack", "chain", "drive", "damping", "load"):
            obj = getattr(design, name)
            if obj is None:
                raise DesignError(f"{key}: the design has no [{name}] table")
            continue
        if name not in fields or fields[name].role != "part":
            raise DesignError(f"{key}: {name} is not a table of the design")
        obj = getattr(obj, name)
    raise DesignError(f"{key}: not a value of the design")


def with_values(design: Design, values: Mapping[str, float | int]) -> Design:
    """The design with fields set to new SI values (checked like a design file)."""
    overrides = []
    for key, value in values.items():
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
    return design_from_table(apply_overrides(design_to_table(design), overrides))
