"""A design over a batch: the struct-of-arrays view the formulas read.

A sweep or a sample evaluates one design with some of its numeric values replaced by
arrays over a batch of B points (``layer2.theta0`` -> shape ``(B,)``). :class:`DesignBatch`
is that view: it answers every attribute of the design objects as they do, with the varied
fields as arrays and the others as the design's own floats, and it evaluates their
properties (``layer.k_a``, ``design.suspended_masses``) on those values, so each derived
quantity keeps its one formula, written once on the design class with NumPy functions.
A single design is the batch with nothing varied, and every formula sees the same code.

Points whose values a design file would refuse are not raised on: :meth:`DesignBatch.
problems` returns, per check, a boolean array of the points that fail it.

>>> import numpy as np
>>> from cellact import designs
>>> batch = DesignBatch(designs.paper_prototype(), {"layer2.theta0": np.radians([6, 8, 10])})
>>> np.round(np.degrees(batch.layers[1].theta0), 6)
array([ 6.,  8., 10.])
>>> round(float(batch.layers[1].k_a), 6)  # unvaried: the design's own float
0.013084
"""

from __future__ import annotations

import dataclasses
import inspect
import types
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cellact.design.fields import RANGE_CHECKS, RANGES
from cellact.errors import DesignError
from cellact.units import KINDS

__all__ = ["DesignBatch", "Problem"]


@dataclasses.dataclass(frozen=True)
class Problem:
    """A check that some points of a batch fail.

    ``reason`` is ``invalid_value`` (a value out of its range) or ``invalid_geometry`` (a
    constraint between values broken); ``where`` names the value or the constraint, and
    ``failed`` is a boolean array over the batch.
    """

    reason: str
    where: str
    message: str
    failed: NDArray[np.bool_]


class DesignBatch:
    """A design whose varied numeric fields are arrays over a batch (batch axis first).

    Parameters
    ----------
    design : Design or design object
        The base: its structure (depth, layer kinds, load) and its unvaried values.
    values : mapping of str to array_like
        Dotted key paths (``layer2.flexure.thickness``, ``chain.units``, ``load.wing_mass``)
        to SI values, each of shape ``(B,)`` (all of one length) or broadcastable to it.
    prefix : str
        The key path of ``design`` inside the whole design (``"layer2."``); for views of
        parts.

    Notes
    -----
    Attribute access follows the design object: a varied field gives its array, another
    field its value, a nested design object (``flexure``, ``stack``, ``layers``) a view of
    it, and a property or method of the class is evaluated on the view, so that it reads
    the varied arrays. Formulas therefore use NumPy functions, never ``math``.
    """

    __slots__ = ("_obj", "_values", "_prefix", "size")

    def __init__(self, design: Any, values: Mapping[str, Any] | None = None,
                 prefix: str = "") -> None:
        arrays = {k: np.asarray(v) for k, v in (values or {}).items()}
        sizes = {a.shape[0] for a in arrays.values() if a.ndim}
        if len(sizes) > 1:
            raise DesignError(f"batch values have different lengths {sorted(sizes)}; expected "
                              "one length for every varied value")
        object.__setattr__(self, "_obj", design)
        object.__setattr__(self, "_values", arrays)
        object.__setattr__(self, "_prefix", prefix)
        object.__setattr__(self, "size", sizes.pop() if sizes else 1)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("a DesignBatch is read-only")

    def __repr__(self) -> str:
        varied = ", ".join(self._values) or "nothing varied"
        return f"DesignBatch({type(self._obj).__name__}, {self.size} points: {varied})"

    # ----- the view ---------------------------------------------------------------------
    def __getattr__(self, name: str) -> Any:
        obj = self._obj
        key = self._prefix + name
        if key in self._values:
            return self._values[key]
        static = inspect.getattr_static(type(obj), name, None)
        if isinstance(static, property):
            return static.fget(self)  # type: ignore[misc]
        if isinstance(static, types.FunctionType):
            return types.MethodType(static, self)
        value = getattr(obj, name)
        if name == "layers":
            return tuple(self._part(layer, f"layer{k}.")
                         for k, layer in enumerate(value, start=1))
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return self._part(value, key + ".")
        return value

    def _part(self, obj: Any, prefix: str) -> DesignBatch:
        view = DesignBatch.__new__(DesignBatch)
        for slot, value in (("_obj", obj), ("_values", self._values), ("_prefix", prefix),
                            ("size", self.size)):
            object.__setattr__(view, slot, value)
        return view

    @property
    def base(self) -> Any:
        """The design object this view stands for."""
        return self._obj

    @property
    def varied(self) -> tuple[str, ...]:
        """The key paths varied over the batch."""
        return tuple(self._values)

    def broadcast(self, value: Any) -> NDArray[Any]:
        """``value`` as an array of shape ``(B,)`` (a view when it is a scalar)."""
        return np.broadcast_to(np.asarray(value), (self.size,))

    # ----- checks -------------------------------------------------------------------------
    def problems(self) -> list[Problem]:
        """Every check some points fail: varied values out of their range, and the
        constraints between values of each design object (``constraints`` on its class,
        the same predicates the design file applies)."""
        out: list[Problem] = []
        if self._prefix:
            raise DesignError("problems() is asked of the whole design, not of a part")
        for key, values in self._values.items():
            spec = _spec(self._obj, key)
            if spec.check is None:
                continue
            with np.errstate(invalid="ignore"):
                ok = RANGE_CHECKS[spec.check](values) & np.isfinite(values)
            if spec.role == "count":
                ok &= values == np.round(values)
            if not np.all(ok):
                what = KINDS[spec.kind].name if spec.kind else "a number"
                out.append(Problem("invalid_value", key, f"{key}: expected {what} "
                                   f"{RANGES[spec.check]}", self.broadcast(~ok)))
        for view in _objects(self):
            for name, predicate, message in getattr(type(view.base), "constraints", ()):
                with np.errstate(invalid="ignore"):
                    ok = np.asarray(predicate(view))
                if not np.all(ok):
                    where = view._prefix.rstrip(".") or "design"
                    out.append(Problem("invalid_geometry", f"{where}.{name}",
                                       f"{where}: {message}", self.broadcast(~ok)))
        return out


def _objects(view: DesignBatch) -> list[DesignBatch]:
    """Views of every design object in the design (depth first)."""
    out = [view]
    obj = view.base
    if not dataclasses.is_dataclass(obj):
        return out
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.name == "layers":
            parts = list(view.layers)
        elif dataclasses.is_dataclass(value) and not isinstance(value, type):
            parts = [getattr(view, f.name)]
        else:
            continue
        for part in parts:
            out += _objects(part)
    return out


def _spec(design: Any, key: str) -> Any:
    from cellact.design.paths import field_at

    _, spec = field_at(design, key)
    return spec
