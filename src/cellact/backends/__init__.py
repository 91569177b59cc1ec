"""Scale-out: a grid of designs cut into chunks, a chunk function mapped over them, stored.

- :mod:`~cellact.backends.plan`: :class:`ChunkPlan`, chunk boundaries from the grid alone;
- :mod:`~cellact.backends.schema`: :class:`Schema`, the layout of a result;
- :mod:`~cellact.backends.store`: sinks (memory / NetCDF / Zarr), writing by region;
- :mod:`~cellact.backends.run`: :func:`map_chunks`, in-process or on Dask;
- :mod:`~cellact.backends.synthetic`: a chunk function of known output, for tests and timings.

Importing this package is cheap: Dask, distributed, xarray and zarr are imported where used.
"""

from cellact.backends.plan import DEFAULT_TARGET, ChunkPlan
from cellact.backends.run import map_chunks
from cellact.backends.schema import Schema, Variable
from cellact.backends.store import (
    RESULT_MARKER,
    MemorySink,
    NetCDFSink,
    ZarrSink,
    is_cellact_result,
)

__all__ = [
    # the modules (``synthetic``: a chunk function of known output, for tests and timings)
    "plan", "schema", "store", "run", "synthetic",
    "ChunkPlan",
    "DEFAULT_TARGET",
    "MemorySink",
    "NetCDFSink",
    "RESULT_MARKER",
    "Schema",
    "Variable",
    "ZarrSink",
    "is_cellact_result",
    "map_chunks",
]
