"""Parameter studies: one to four design values varied over a grid.

The grid is evaluated by the design-space engine (:func:`cellact.analysis.design_space.
evaluate`: batched statics and natural frequencies, no per-design Python), cut into
chunks of at least 10⁵ designs (:class:`cellact.backends.ChunkPlan`) that run in this
process, on a Dask LocalCluster or on a given scheduler (:func:`cellact.backends.
map_chunks`), and stored by region in memory, NetCDF or Zarr: the result is the same
whatever the chunking or the number of workers. Points that a design file would refuse,
or whose rhombus goes flat or flexures yield, do not abort the sweep: they are flagged in
``status`` (CF ``flag_masks``/``flag_meanings``), and :func:`summarize` counts them.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cellact.analysis.design_space import OUTPUTS, STATUS, evaluate
from cellact.design.chain import Design
from cellact.design.paths import field_at
from cellact.errors import DesignError
from cellact.units import KINDS, parse_number, parse_quantity

__all__ = ["Axis", "parse_axis", "sweep", "SweepChunk", "result_schema", "summarize",
           "Summary", "check_run", "MAX_AXES", "MAX_MODES", "MAX_POINTS", "MAX_MEMORY_RESULT"]

#: Values a sweep varies at most.
MAX_AXES = 4
#: Natural frequencies kept per point, at most.
MAX_MODES = 64
#: Designs in one sweep or sample, at most (about three hours at 10⁶ designs/s).
MAX_POINTS = 10**10
#: Bytes of a result held in memory (no ``-o``, or ``-o .nc``), at most; beyond, ``.zarr``.
MAX_MEMORY_RESULT = 8 * 2**30

_SCHEDULER = re.compile(r"^(tcp|tls|ucx|inproc)://[^\s/:]+(:\d{1,5})?/?$")

_RANGE = re.compile(r"^\s*(?P<start>[^.][^:]*?)\s*\.\.\s*(?P<stop>[^:]+?)\s*:\s*(?P<n>\d+)"
                    r"\s*(?::\s*(?P<scale>lin|log))?\s*$")


@dataclass(frozen=True)
class Axis:
    """A varied design value: its key path, SI values, SI unit and display unit."""

    key: str
    values: NDArray[np.float64]
    unit: str
    display: str


def parse_axis(design: Design, spec: str) -> Axis:
    """``KEY=START..STOP:N[:log]``, e.g. ``layer2.flexure.thickness=0.05 mm..0.2 mm:50``."""
    key, sep, rng = spec.partition("=")
    key = key.strip()
    if not sep:
        raise DesignError(f"--vary {spec!r}: expected KEY=START..STOP:N, e.g. "
                          "layer2.flexure.thickness=0.05 mm..0.2 mm:50")
    _, field = field_at(design, key)
    m = _RANGE.match(rng.strip().strip('"'))
    if not m:
        raise DesignError(f"--vary {key}={rng}: expected START..STOP:N[:log], e.g. "
                          "0.05 mm..0.2 mm:50")
    if len(m.group("n")) > 12:
        raise DesignError(f"--vary {key}: {m.group('n')[:12]}... points; expected a count "
                          "of at most 12 digits")
    n = int(m.group("n"))
    if n < 2:
        raise DesignError(f"--vary {key}: {n} points; expected at least 2")
    if field.role == "quantity":
        assert field.kind is not None
        lo = parse_quantity(m.group("start"), field.kind, f"--vary {key} start")
        hi = parse_quantity(m.group("stop"), field.kind, f"--vary {key} stop")
        unit, display = KINDS[field.kind].si, KINDS[field.kind].display
    elif field.role in ("count", "number"):
        lo = parse_number(m.group("start"), f"--vary {key} start")
        hi = parse_number(m.group("stop"), f"--vary {key} stop")
        unit = display = "1"
    else:
        raise DesignError(f"--vary {key}: only numeric values can be varied")
    if m.group("scale") == "log":
        if lo <= 0 or hi <= 0:
            raise DesignError(f"--vary {key}: a log range needs positive ends")
        values = np.geomspace(lo, hi, n)
    else:
        values = np.linspace(lo, hi, n)
    if field.role == "count":
        if lo != round(lo) or hi != round(hi):
            raise DesignError(f"--vary {key}: {lo:g}..{hi:g}: expected whole numbers")
        values = np.unique(np.round(values))
        if len(values) < n:
            raise DesignError(f"--vary {key}: {n} points asked for between {lo:g} and {hi:g}; "
                              f"there are only {len(values)} whole numbers there")
    return Axis(key, values, unit, display)


@dataclass(frozen=True)
class SweepChunk:
    """The chunk function of a sweep: chunk ``i`` of the plan, evaluated (picklable, so
    that Dask workers run it; it depends on nothing but ``i``)."""

    design: Design
    keys: tuple[str, ...]
    values: tuple[NDArray[np.float64], ...]
    plan: Any  # cellact.backends.ChunkPlan
    modes: int
    voltage: float | None = None

    def __call__(self, i: int) -> dict[str, NDArray[Any]]:
        block = self.plan.block(i)
        shape = tuple(s.stop - s.start for s in block)
        grids = np.meshgrid(*(v[s] for v, s in zip(self.values, block, strict=True)),
                            indexing="ij")
        out = evaluate(self.design, {k: g.ravel() for k, g in zip(self.keys, grids,
                                                                   strict=True)},
                       modes=self.modes, voltage=self.voltage)
        return {name: a.reshape(shape + a.shape[1:]) for name, a in out.items()}


def result_schema(dims: Sequence[str], coords: dict[str, Any], modes: int,
                  attrs: dict[str, Any], inputs: dict[str, tuple] | None = None) -> Any:
    """The :class:`cellact.backends.Schema` of a design-space result over ``dims``: the
    outputs, ``status``, and ``inputs`` (variables of the varied values, for a sample)."""
    from cellact.backends import Schema

    dims = tuple(dims)
    variables: dict[str, tuple] = dict(inputs or {})
    for name, (unit, text, has_mode) in OUTPUTS.items():
        variables[name] = ((*dims, "mode") if has_mode else dims, "f8",
                           {"units": unit, "long_name": text})
    variables["status"] = (dims, "i1", {
        "long_name": "why a point is not usable (0: it is)",
        "flag_masks": np.array([bit for bit, _ in STATUS.values()], dtype="i1"),
        "flag_meanings": " ".join(STATUS),
        "comment": "; ".join(f"{name}: {text}" for name, (_, text) in STATUS.items())})
    coords = {**coords, "mode": ("mode", np.arange(1, modes + 1))}
    return Schema(dims, variables, coords=coords, attrs=attrs)


def sweep(design: Design, axes: Sequence[Axis], modes: int = 4, voltage: float | None = None,
          output: str | Path | None = None, workers: int | None = None,
          scheduler: str | None = None, overwrite: bool = False,
          progress: Callable[[int, int], None] | None = None,
          chunk_size: int | None = None, memory_limit: float = MAX_MEMORY_RESULT) -> Any:
    """Natural frequencies and static figures over the grid of ``axes`` (one to four).

    Parameters
    ----------
    design : Design
    axes : sequence of Axis
        The varied values (:func:`parse_axis`); the grid is their product, C order.
    modes : int
        Natural frequencies kept per point.
    voltage : float, optional
        Drive voltage of the statics (default: the stack's maximum).
    output : path, optional
        ``.nc`` (NetCDF, built in memory and written at the end) or ``.zarr`` (written
        chunk by chunk, for results larger than memory); in memory when not given.
    workers, scheduler
        Run on a new Dask LocalCluster of ``workers`` processes, or on the cluster at
        ``scheduler`` (see :func:`cellact.backends.map_chunks`).
    overwrite : bool
        Replace an existing output (a Zarr store only when it is an earlier cellact result).
    progress : callable, optional
        ``progress(done, total)`` after each chunk.
    chunk_size : int, optional
        Least designs per chunk (default :data:`cellact.backends.DEFAULT_TARGET`).

    Returns
    -------
    xarray.Dataset
        Dimensions ``axes`` (+ ``mode``); variables of
        :data:`cellact.analysis.design_space.OUTPUTS` and ``status``; units in the
        attributes. Lazy (dask arrays) for Zarr.
    """
    from cellact.backends import DEFAULT_TARGET, ChunkPlan, map_chunks

    if not 1 <= len(axes) <= MAX_AXES:
        raise DesignError(f"{len(axes)} --vary options: expected one to {MAX_AXES}")
    if len({a.key for a in axes}) != len(axes):
        raise DesignError("--vary: each key may be varied once")
    if modes < 1:
        raise DesignError(f"--modes {modes}: expected at least 1")
    check_run(math.prod(len(a.values) for a in axes), modes, output, workers, scheduler,
              memory_limit)
    dims = [a.key for a in axes]
    plan = ChunkPlan(tuple(len(a.values) for a in axes), chunk_size or DEFAULT_TARGET)
    coords = {a.key: (a.key, a.values, {"units": a.unit, "display_units": a.display})
              for a in axes}
    attrs = {"design": design.name, "formulation": "derived", "varied": ", ".join(dims),
             "points": int(np.prod(plan.shape))}
    schema = result_schema(dims, coords, modes, attrs)
    sink = _sink(output, schema, "sweep", overwrite)
    task = SweepChunk(design, tuple(dims), tuple(a.values for a in axes), plan, modes, voltage)
    return map_chunks(task, plan, sink=sink, workers=workers, scheduler=scheduler,
                      progress=progress)


def check_run(points: int, modes: int, output: str | Path | None, workers: int | None,
              scheduler: str | None, memory_limit: float = MAX_MEMORY_RESULT) -> None:
    """Refuse, before any work, a run that cannot be done as asked: too many designs or
    modes, a result larger than ``memory_limit`` bytes held in memory without ``.zarr``,
    both backends, too many workers for this machine, or a scheduler address that is not
    one."""
    if not 1 <= modes <= MAX_MODES:
        raise DesignError(f"--modes {modes}: expected from 1 to {MAX_MODES}")
    if points > MAX_POINTS:
        raise DesignError(f"{points:,} designs: more than the {MAX_POINTS:.0e} a run takes "
                          f"(about {points / 1e6 / 3600:,.0f} hours at 10⁶ designs/s); "
                          "use fewer points")
    size = points * (modes + len(OUTPUTS)) * 8
    zarr = output is not None and Path(output).suffix.lower() == ".zarr"
    if not zarr and size > memory_limit:
        raise DesignError(f"{points:,} designs make a result of {size / 2**30:,.3g} GiB, more "
                          f"than the {memory_limit / 2**30:.3g} GiB held in memory; write it "
                          "chunk by chunk with -o out.zarr, or raise --max-memory")
    if workers is not None and scheduler is not None:
        raise DesignError("give either --workers or --scheduler, not both")
    cores = os.cpu_count() or 1
    if workers is not None and not 1 <= workers <= 4 * cores:
        raise DesignError(f"--workers {workers}: expected from 1 to {4 * cores} on this "
                          f"machine of {cores} cores (a larger cluster: --scheduler)")
    if scheduler is not None and not _SCHEDULER.match(scheduler):
        raise DesignError(f"--scheduler {scheduler[:60]!r}: expected a Dask scheduler address "
                          "such as tcp://10.0.0.5:8786")


def _sink(output: str | Path | None, schema: Any, kind: str, overwrite: bool) -> Any:
    """Where a result goes, by the output's suffix; an existing file is refused unless
    ``overwrite``."""
    from cellact.backends import MemorySink, NetCDFSink, ZarrSink

    if output is None:
        return MemorySink(schema)
    path = Path(output)
    suffix = path.suffix.lower()
    if suffix == ".zarr":
        return ZarrSink(path, schema, kind=kind, overwrite=overwrite)
    if suffix != ".nc":
        raise DesignError(f"-o {path}: expected a .nc (NetCDF) or .zarr (Zarr) file name")
    if path.exists() and not overwrite:
        raise DesignError(f"-o {path}: exists already; choose a new name (or --force)")
    return NetCDFSink(path, schema)


@dataclass(frozen=True)
class Summary:
    """What a result holds, in a few numbers: points, usable points, the count of each
    :data:`STATUS` reason, and each output's range over the usable points (SI; the keys
    ``"natural_frequency, mode 1"``, ``"free_displacement"``, ...)."""

    points: int
    usable: int
    reasons: dict[str, int]
    ranges: dict[str, tuple[float, float]]


def summarize(ds: Any) -> Summary:
    """Counts and ranges of a design-space result, read block by block (a Zarr result
    larger than memory included); independent of how it was chunked."""
    status = ds["status"]
    grid = status.dims
    reasons = dict.fromkeys(STATUS, 0)
    lows: dict[str, NDArray[Any]] = {}
    highs: dict[str, NDArray[Any]] = {}
    usable = 0
    first = grid[0]
    step = max(1, int(1e6 // max(1, math.prod(status.shape[1:]))))
    for start in range(0, status.shape[0], step):
        part = ds.isel({first: slice(start, start + step)})
        flags = np.asarray(part["status"].values)
        ok = flags == 0
        usable += int(ok.sum())
        for name, (bit, _) in STATUS.items():
            reasons[name] += int(np.count_nonzero(flags & bit))
        for name in OUTPUTS:
            if name not in part:
                continue
            values = np.asarray(part[name].values)
            keep = values[ok]  # (usable points, [mode])
            if keep.size == 0:
                continue
            with warnings.catch_warnings():  # a mode the designs do not have is all NaN
                warnings.simplefilter("ignore", RuntimeWarning)
                lo, hi = np.nanmin(keep, axis=0), np.nanmax(keep, axis=0)
            lows[name] = lo if name not in lows else np.fmin(lows[name], lo)
            highs[name] = hi if name not in highs else np.fmax(highs[name], hi)
    ranges: dict[str, Any] = {}
    for name in lows:
        lo, hi = np.atleast_1d(lows[name]), np.atleast_1d(highs[name])
        if OUTPUTS[name][2]:
            for m, (a, b) in enumerate(zip(lo, hi, strict=True), start=1):
                if np.isfinite(a):
                    ranges[f"{name}, mode {m}"] = (float(a), float(b))
        elif np.isfinite(lo[0]):
            ranges[name] = (float(lo[0]), float(hi[0]))
    return Summary(points=int(math.prod(status.shape)), usable=usable, reasons=reasons,
                   ranges=ranges)
