"""Sinks: where the chunks of a result go, each written into its region of the grid.

Every sink writes a chunk by its region, never by arrival order, so a result is the same
whatever the backend, the worker count or the order in which chunks finish.

- :class:`MemorySink` preallocates NumPy arrays and returns an ``xarray.Dataset``;
- :class:`NetCDFSink` is the memory sink written at the end to a temporary file beside the
  target and moved into place (``os.replace``);
- :class:`ZarrSink` is for results larger than memory: the store is created up front with
  one Zarr chunk per plan block, and each chunk is written into its region as it finishes,
  by the Dask worker that computed it (the client holds no result arrays). The store is
  built in a temporary sibling folder and renamed into place at the end; a failed run
  leaves nothing.

A sink's life: ``open(plan)``, then ``write(i, arrays)`` for each chunk (or, on Dask, the
picklable ``writer()`` called on the worker), then ``commit()`` (returns the result) or
``abort()`` (removes what was written).
"""

from __future__ import annotations

import json
import os
import shutil
import time
import uuid
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, cast

import numpy as np

from cellact.backends.plan import ChunkPlan
from cellact.backends.schema import Schema
from cellact.errors import BackendError

__all__ = ["Sink", "MemorySink", "NetCDFSink", "ZarrSink", "ZarrWriter", "RESULT_MARKER",
           "is_cellact_result", "check_chunk"]

#: Root attribute of every Zarr store cellact writes; its value names the command.
RESULT_MARKER = "cellact_result"

Region = tuple[slice, ...]
Arrays = Mapping[str, np.ndarray]


class Sink(Protocol):
    """Where the chunks of a result go (see the module docstring for the life of a sink)."""

    def open(self, plan: ChunkPlan) -> None: ...

    def writer(self) -> Callable[[int, Region, Arrays], None] | None: ...

    def write(self, i: int, region: Region, arrays: Arrays) -> None: ...

    def commit(self) -> Any: ...

    def abort(self) -> None: ...


def check_chunk(layout: Mapping[str, tuple[np.dtype, tuple[int, ...]]], i: int,
                region: Region, arrays: Arrays) -> dict[str, np.ndarray]:
    """The arrays of chunk ``i`` in the dtypes of ``layout`` (:meth:`Schema.layout`); raise
    unless they are its variables, each of shape region shape + trailing shape."""
    if not isinstance(arrays, Mapping):
        raise ValueError(f"chunk {i}: the chunk function returned {type(arrays).__name__}; "
                         "expected a dict of arrays")
    if set(arrays) != set(layout):
        raise ValueError(f"chunk {i}: variables {sorted(arrays)}; expected {sorted(layout)}")
    block = tuple(s.stop - s.start for s in region)
    out = {}
    for name, (dtype, trailing) in layout.items():
        a = np.asarray(arrays[name])
        expected = block + trailing
        if a.shape != expected:
            raise ValueError(f"chunk {i}: {name!r} has shape {a.shape}; expected {expected}")
        out[name] = a.astype(dtype, copy=False)
    return out


def _empty(shape: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    # NaN where a float is never written (cannot happen when every chunk is), zero otherwise
    if np.issubdtype(dtype, np.floating) or np.issubdtype(dtype, np.complexfloating):
        return np.full(shape, np.nan, dtype=dtype)
    return np.zeros(shape, dtype=dtype)


class MemorySink:
    """Preallocated NumPy arrays filled by region; ``commit()`` returns an ``xarray.Dataset``.

    Parameters
    ----------
    schema : Schema
        Variables, coordinates and attributes of the result.
    """

    def __init__(self, schema: Schema) -> None:
        self.schema = schema
        self._arrays: dict[str, np.ndarray] | None = None

    def open(self, plan: ChunkPlan) -> None:
        """Allocate one array per variable: grid shape + trailing shape."""
        self.schema.check_grid(plan.shape)
        self._arrays = {name: _empty(plan.shape + self.schema.trailing(name), spec.dtype)
                        for name, spec in self.schema.specs().items()}

    def writer(self) -> None:
        """None: the arrays live in the client, so chunks come back to it."""
        return None

    def write(self, i: int, region: Region, arrays: Arrays) -> None:
        """Copy chunk ``i`` into its region."""
        assert self._arrays is not None, "open() first"
        for name, a in check_chunk(self.schema.layout(), i, region, arrays).items():
            self._arrays[name][region] = a

    def dataset(self):  # noqa: ANN201
        """The arrays as an ``xarray.Dataset`` with the schema's coordinates and attrs."""
        import xarray as xr

        assert self._arrays is not None, "open() first"
        data = {name: (spec.dims, self._arrays[name], dict(spec.attrs))
                for name, spec in self.schema.specs().items()}
        return xr.Dataset(data, coords=dict(self.schema.coords), attrs=dict(self.schema.attrs))

    def commit(self):  # noqa: ANN201
        """The result as an ``xarray.Dataset``."""
        return self.dataset()

    def abort(self) -> None:
        """Drop the arrays."""
        self._arrays = None


def _sibling(path: Path, what: str) -> Path:
    """A new hidden path beside ``path``: ``.NAME.WHAT-<random>``."""
    return path.with_name(f".{path.name}.{what}-{uuid.uuid4().hex[:12]}")


def _check_parent(path: Path) -> None:
    if not path.parent.is_dir():
        raise BackendError(f"output {str(path)!r}: folder {str(path.parent)!r} does not "
                           "exist; expected an existing folder")


class NetCDFSink(MemorySink):
    """The memory sink, written at the end as NetCDF (engine ``"scipy"``, NetCDF3).

    The file is written to a temporary file in the target's folder and moved into place
    with ``os.replace``, so a failed run leaves no partial file; an existing file is
    replaced. The target's folder must exist (checked here, before any work).
    """

    def __init__(self, path: str | os.PathLike, schema: Schema) -> None:
        super().__init__(schema)
        self.path = Path(path).absolute()
        _check_parent(self.path)
        if self.path.is_dir():
            raise BackendError(f"output {str(self.path)!r} is a folder; expected a NetCDF file")

    def commit(self):  # noqa: ANN201
        """Write the file, move it into place and return the dataset."""
        ds = self.dataset()
        tmp = _sibling(self.path, "tmp")
        try:
            ds.to_netcdf(tmp, engine="scipy")
            os.replace(tmp, self.path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        return ds


def is_cellact_result(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a Zarr store that cellact wrote (its root carries the marker)."""
    meta = Path(path) / "zarr.json"
    try:
        with open(meta, encoding="utf-8") as f:
            root = json.load(f)
    except (OSError, ValueError):
        return False
    return isinstance(root, dict) and root.get("node_type") == "group" \
        and RESULT_MARKER in root.get("attributes", {})


@dataclass(frozen=True)
class ZarrWriter:
    """Writes one chunk into its region of a Zarr store; picklable, runs on a worker.

    ``path`` must be reachable by the worker under the same name (the same machine, or a
    shared filesystem for a remote cluster).
    """

    path: str
    layout: Mapping[str, tuple[np.dtype, tuple[int, ...]]]  # Schema.layout(): no coordinates

    def __call__(self, i: int, region: Region, arrays: Arrays) -> None:
        import zarr

        arrays = check_chunk(self.layout, i, region, arrays)
        # mode r+: fails, rather than creating a stray store, when the run was aborted
        group = zarr.open_group(self.path, mode="r+", use_consolidated=False)
        for name, a in arrays.items():
            cast(Any, group[name])[region] = a  # region along the grid; trailing axes whole


#: Removals of an aborted Zarr store, 0.2 s apart (:meth:`ZarrSink.abort`).
ABORT_ATTEMPTS = 25


class ZarrSink:
    """A Zarr (v3) store written chunk by chunk, for results larger than memory.

    Parameters
    ----------
    path : path-like
        The store to create, e.g. ``out.zarr``. Refused when it exists, unless it is an
        earlier cellact result (root attribute :data:`RESULT_MARKER`) and ``overwrite`` is
        true; nothing else is ever deleted.
    schema : Schema
        Variables, coordinates and attributes of the result.
    kind : str
        The command that writes it (``"sweep"``, ``"sample"``), stored as the marker's value.
    overwrite : bool
        Replace an earlier cellact result at ``path`` (at the end, once the new one is whole).

    Notes
    -----
    The Zarr chunks are the plan's blocks (grid block + whole trailing axes), so two chunks
    of the plan never write to the same Zarr chunk. ``commit()`` returns the result opened
    lazily (``xarray.open_zarr``).
    """

    def __init__(self, path: str | os.PathLike, schema: Schema, kind: str = "sweep",
                 overwrite: bool = False) -> None:
        self.path = Path(path).absolute()
        self.schema = schema
        self.kind = kind
        self.overwrite = overwrite
        self._tmp: Path | None = None
        _check_parent(self.path)
        self._check_target()

    def _check_target(self) -> None:
        if not os.path.lexists(self.path):
            return
        if not is_cellact_result(self.path):
            raise BackendError(f"output {str(self.path)!r} exists and is not a cellact "
                               "result; expected a new path")
        if not self.overwrite:
            raise BackendError(f"output {str(self.path)!r} exists (an earlier cellact "
                               "result); expected a new path, or overwrite")

    def open(self, plan: ChunkPlan) -> None:
        """Create the store in a temporary sibling folder: metadata and coordinates only."""
        import dask.array as da
        import xarray as xr

        self.schema.check_grid(plan.shape)
        self._tmp = _sibling(self.path, "tmp")
        data = {}
        for name, spec in self.schema.specs().items():
            trailing = self.schema.trailing(name)
            template = da.empty(plan.shape + trailing, dtype=spec.dtype,
                                chunks=plan.block_shape + trailing)  # lazy: no memory
            data[name] = (spec.dims, template, dict(spec.attrs))
        attrs = {**self.schema.attrs, RESULT_MARKER: self.kind}
        ds = xr.Dataset(data, coords=dict(self.schema.coords), attrs=attrs)
        try:
            with warnings.catch_warnings():
                # consolidated metadata is not (yet) part of the Zarr v3 specification
                warnings.filterwarnings("ignore", message="Consolidated metadata")
                ds.to_zarr(self._tmp, mode="w-", compute=False, zarr_format=3,
                           consolidated=True)
        except BaseException:
            self.abort()
            raise

    def writer(self) -> ZarrWriter:
        """The picklable writer that workers call with each chunk they compute."""
        assert self._tmp is not None, "open() first"
        return ZarrWriter(str(self._tmp), self.schema.layout())

    def write(self, i: int, region: Region, arrays: Arrays) -> None:
        """Write chunk ``i`` into its region (in this process)."""
        self.writer()(i, region, arrays)

    def commit(self):  # noqa: ANN201
        """Move the finished store into place and return it opened lazily."""
        import xarray as xr

        assert self._tmp is not None, "open() first"
        self._check_target()  # again: something may have appeared meanwhile
        from cellact.outputs import replace_with_backup

        # an earlier cellact result (overwrite=True) is kept aside until the new one is in
        old = replace_with_backup(self._tmp, self.path, _sibling(self.path, "old"))
        self._tmp = None
        if old is not None:  # the earlier result (or a link to it), now replaced
            old.unlink() if old.is_symlink() else shutil.rmtree(old)
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Consolidated metadata")
            return xr.open_zarr(self.path, consolidated=True)

    def abort(self) -> None:
        """Remove the temporary store (never the target). A removal that races a write
        still finishing (a worker's last chunk, flushed as its process ends) leaves files
        behind, so it is repeated until the store is gone, for up to a few seconds."""
        if self._tmp is not None:
            for _ in range(ABORT_ATTEMPTS):
                shutil.rmtree(self._tmp, ignore_errors=True)
                if not self._tmp.exists():
                    break
                time.sleep(0.2)
            self._tmp = None
