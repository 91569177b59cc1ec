"""What a chunked result holds: its variables, coordinates and attributes, known up front.

A sink needs the result's layout before the first chunk arrives (to preallocate arrays or
to create a Zarr store), and the chunk function's output is checked against it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

__all__ = ["Schema", "Variable"]


@dataclass(frozen=True)
class Variable:
    """One result variable: its dimensions (grid first, then trailing), dtype and attrs."""

    dims: tuple[str, ...]
    dtype: np.dtype
    attrs: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Schema:
    """The layout of a result over a grid: grid dimensions, variables, coordinates, attrs.

    Parameters
    ----------
    dims : tuple of str
        Names of the grid's dimensions, one per axis of the :class:`ChunkPlan`.
    variables : mapping
        ``{name: (dims, dtype)}`` or ``{name: (dims, dtype, attrs)}``; each variable's
        ``dims`` start with the grid's ``dims`` and may add trailing ones (e.g. ``mode``).
    coords : mapping
        Coordinates as :class:`xarray.Dataset` takes them: ``{name: (dim, values, attrs)}``
        or ``{name: values}``. Every trailing dimension needs its coordinate, or a length
        in ``sizes``.
    attrs : mapping
        Attributes of the dataset (plain values: they go into NetCDF and Zarr metadata).
    sizes : mapping
        Lengths of trailing dimensions that have no coordinate.

    Examples
    --------
    >>> import numpy as np
    >>> s = Schema(("x",), {"f": (("x", "mode"), "f8", {"units": "Hz"})},
    ...            coords={"x": ("x", np.arange(5.0)), "mode": ("mode", [1, 2])})
    >>> s.trailing("f"), s.grid_shape
    ((2,), (5,))
    """

    dims: tuple[str, ...]
    variables: Mapping[str, Variable | tuple]
    coords: Mapping[str, Any] = field(default_factory=dict)
    attrs: Mapping[str, Any] = field(default_factory=dict)
    sizes: Mapping[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        dims = tuple(self.dims)
        object.__setattr__(self, "dims", dims)
        variables: dict[str, Variable] = {}
        for name, spec in self.variables.items():
            if not isinstance(spec, Variable):
                spec = Variable(tuple(spec[0]), np.dtype(spec[1]),
                                dict(spec[2]) if len(spec) > 2 else {})
            else:
                spec = Variable(tuple(spec.dims), np.dtype(spec.dtype), dict(spec.attrs))
            if spec.dims[:len(dims)] != dims:
                raise ValueError(f"variable {name!r} has dimensions {spec.dims}; expected them "
                                 f"to start with the grid's {dims}")
            variables[name] = spec
        if not variables:
            raise ValueError("schema has no variables; expected at least one")
        object.__setattr__(self, "variables", variables)
        lengths = dict(self.sizes)
        for name, value in self.coords.items():
            if isinstance(value, tuple):
                cdims = (value[0],) if isinstance(value[0], str) else tuple(value[0])
                values = np.asarray(value[1])
            else:
                cdims, values = (name,), np.asarray(value)
            for d, n in zip(cdims, values.shape, strict=True):
                lengths.setdefault(d, n)
        for name, spec in variables.items():
            for d in spec.dims[len(dims):]:
                if d not in lengths:
                    raise ValueError(f"variable {name!r}: trailing dimension {d!r} has no "
                                     "coordinate and no length in sizes")
        object.__setattr__(self, "sizes", lengths)

    def specs(self) -> dict[str, Variable]:
        """The variables, each a :class:`Variable` (tuples given are converted)."""
        return cast(dict[str, Variable], self.variables)

    @property
    def grid_shape(self) -> tuple[int, ...]:
        """Shape of the grid as the coordinates give it (empty entries when unknown)."""
        return tuple(self.sizes[d] for d in self.dims if d in self.sizes)

    def trailing(self, name: str) -> tuple[int, ...]:
        """Shape of variable ``name`` after the grid's dimensions, e.g. ``(modes,)``."""
        spec = self.specs()[name]
        return tuple(self.sizes[d] for d in spec.dims[len(self.dims):])

    def layout(self) -> dict[str, tuple[np.dtype, tuple[int, ...]]]:
        """``{name: (dtype, trailing shape)}``: all a writer needs to check a chunk (small,
        unlike the coordinates, so it is what travels to the workers with every task)."""
        return {name: (spec.dtype, self.trailing(name)) for name, spec in self.specs().items()}

    def check_grid(self, shape: tuple[int, ...]) -> None:
        """Raise unless the grid's coordinates (where given) agree with a plan's ``shape``."""
        if len(shape) != len(self.dims):
            raise ValueError(f"grid of shape {shape} for dimensions {self.dims}; expected "
                             f"{len(self.dims)} axes")
        for d, n in zip(self.dims, shape, strict=True):
            if d in self.sizes and self.sizes[d] != n:
                raise ValueError(f"dimension {d!r} has {self.sizes[d]} coordinate values; "
                                 f"expected {n}, the plan's length")
