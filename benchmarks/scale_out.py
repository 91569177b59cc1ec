"""Scale-out to Zarr: peak memory and speed-up of two Dask workers over one.

``zarr_rows(factory)`` measures any chunk function: the lead calls it with the real engine;
``rows()`` runs it on :func:`cellact.backends.synthetic.synthetic_chunk`, whose cost per
design (≈ 1 µs) is that of the batched engine, to measure the machinery alone. Peak memory
is the resident set of the client and every process under it (the workers of a
LocalCluster are its children), summed, sampled every 0.2 s in a thread (about 1 ms of CPU
a sample).

Run alone: ``python benchmarks/scale_out.py [DESIGNS]`` (default 10⁸).
"""

from __future__ import annotations

import functools
import math
import os
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

from common import Row

from cellact.backends import ChunkPlan, ZarrSink, map_chunks
from cellact.backends.schema import Schema
from cellact.backends.synthetic import synthetic_chunk, synthetic_schema

__all__ = ["rows", "zarr_rows", "synthetic_factory", "PeakMemory"]

GiB = 2**30

#: ``factory(plan) -> (fn, schema)``: a picklable chunk function over ``plan`` and its layout.
Factory = Callable[[ChunkPlan], tuple[Callable, Schema]]


class PeakMemory:
    """Peak of the summed RSS (bytes) of this process and all its descendants, while open;
    also the CPU time (s) each used meanwhile (``cpu_client``, ``cpu_children``) and the
    machine's load average at the end (other programs on the machine skew the times)."""

    def __init__(self, interval: float = 0.2) -> None:
        import psutil

        self.interval = interval
        self.peak = 0
        self.peak_client = 0
        self.cpu_client = 0.0
        self.cpu_children = 0.0
        self.load = 0.0
        self._cpu: dict[int, float] = {}  # last CPU time seen of each descendant
        self._start = self._cpu_of(psutil.Process())
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    @staticmethod
    def _cpu_of(process) -> float:  # noqa: ANN001
        t = process.cpu_times()
        return t.user + t.system

    def _sample(self) -> None:
        import psutil

        me = psutil.Process()
        own = me.memory_info().rss
        total = own
        for child in me.children(recursive=True):
            try:
                total += child.memory_info().rss
                self._cpu[child.pid] = self._cpu_of(child)
            except psutil.Error:  # ended meanwhile
                pass
        self.peak = max(self.peak, total)
        self.peak_client = max(self.peak_client, own)
        self.cpu_client = self._cpu_of(me) - self._start
        self.cpu_children = sum(self._cpu.values())

    def _run(self) -> None:
        while not self._stop.is_set():
            self._sample()
            self._stop.wait(self.interval)

    def __enter__(self) -> PeakMemory:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
        self._sample()
        self.load = os.getloadavg()[0]

    def cpu(self) -> str:
        """CPU seconds of client and workers, and the load average, for a row's note."""
        return (f"CPU client {self.cpu_client:.3g} s + workers {self.cpu_children:.3g} s, "
                f"load {self.load:.1f}")


def synthetic_factory(plan: ChunkPlan) -> tuple[Callable, Schema]:
    """The synthetic chunk function over ``plan`` (4 modes) and its schema."""
    return functools.partial(synthetic_chunk, plan=plan, modes=4), synthetic_schema(plan.shape)


def _grid(designs: int) -> tuple[int, ...]:
    """A square two-axis grid of about ``designs`` designs (a sweep of two ``--vary``)."""
    side = math.isqrt(designs)
    return (side, designs // side)


def _run(factory: Factory, shape: tuple[int, ...], workers: int | None) \
        -> tuple[float, PeakMemory]:
    plan = ChunkPlan(shape)
    fn, schema = factory(plan)
    with tempfile.TemporaryDirectory(prefix="cellact-bench-") as folder:
        with PeakMemory() as mem:
            t = time.perf_counter()
            map_chunks(fn, plan, sink=ZarrSink(Path(folder) / "out.zarr", schema),
                       workers=workers)
            seconds = time.perf_counter() - t
    return seconds, mem


def zarr_rows(factory: Factory, designs: int = 10**8, what: str = "") -> list[Row]:
    """Rows for ``designs`` designs to Zarr: 2 workers against 1 (time), and peak memory.

    Each run is the whole ``map_chunks`` call, the LocalCluster's start and stop included.
    """
    shape = _grid(designs)
    n = math.prod(shape)
    t1, m1 = _run(factory, shape, workers=1)
    t2, m2 = _run(factory, shape, workers=2)
    speedup = t1 / t2
    case = f"{n:.0e} designs to Zarr, grid {shape[0]} x {shape[1]}{what}"
    return [
        Row(f"{case}: 2 workers", "API", f"{t2:.3g} s ({n / t2:.3g} designs/s)",
            ">= 1.6x one worker", speedup >= 1.6, f"1 worker {t1:.3g} s", speedup,
            f"2 workers: {m2.cpu()}; 1 worker: {m1.cpu()}"),
        Row(f"{case}: peak memory, 2 workers", "API", f"{m2.peak / GiB:.2f} GiB", "< 2 GiB",
            m2.peak < 2 * GiB, "", None,
            f"client {m2.peak_client / GiB:.2f} GiB; 1 worker {m1.peak / GiB:.2f} GiB total"),
    ]


def serial_row(factory: Factory, designs: int) -> Row:
    """The in-process backend on the same grid, for reference (no target)."""
    shape = _grid(designs)
    t0, m0 = _run(factory, shape, workers=None)
    n = math.prod(shape)
    return Row(f"{n:.0e} designs to Zarr, in-process", "API",
               f"{t0:.3g} s ({n / t0:.3g} designs/s)", "", True, "", None,
               f"peak {m0.peak / GiB:.2f} GiB; {m0.cpu()}")


def rows(designs: int = 10**8) -> list[Row]:
    """The scale-out rows on the synthetic chunk function (the machinery alone)."""
    return [serial_row(synthetic_factory, designs),
            *zarr_rows(synthetic_factory, designs, what=" (synthetic chunk)")]


if __name__ == "__main__":
    for row in rows(int(float(sys.argv[1])) if len(sys.argv) > 1 else 10**8):
        print(row)
