"""Map a chunk function over the chunks of a plan: in-process, or on a Dask cluster.

Three backends, one result: in-process (a loop, the default), a ``dask.distributed``
LocalCluster of ``workers`` processes (one thread each), or an existing cluster at a
``scheduler`` address (the same code path as a LocalCluster). A chunk's output depends on
nothing but its index, and the sink writes it into its region of the grid, so the result
is bit-identical whatever the backend, the worker count or the order chunks finish in.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager, suppress
from typing import Any

import numpy as np

from cellact.backends.plan import ChunkPlan
from cellact.backends.store import Region, Sink
from cellact.errors import BackendError

__all__ = ["map_chunks", "connect", "local_cluster", "CONNECT_TIMEOUT"]

#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT = 5.0

ChunkFn = Callable[[int], Mapping[str, np.ndarray]]


def _compute_and_write(fn: ChunkFn, write: Callable[[int, Region, Any], None], i: int,
                       region: Region) -> int:
    """Task run on a worker: compute chunk ``i`` and write it; nothing goes back but ``i``."""
    write(i, region, fn(i))
    return i


def local_cluster(workers: int) -> Any:
    """A new ``distributed.LocalCluster`` of ``workers`` processes, one thread each.

    No dashboard; the scheduler's HTTP server (metrics) takes a free port, so a second
    cluster on the machine neither clashes nor warns. The workers keep glibc's default
    memory allocation: Dask's default ``MALLOC_TRIM_THRESHOLD_=65536`` turns off glibc's
    adaptive mmap threshold, so that every NumPy temporary over 128 kB is mapped afresh and
    page-faulted in, which doubles the cost of a chunk of 10⁵ designs. The memory a
    worker keeps after a chunk is its largest chunk's temporaries, bounded.
    """
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=None,
                            scheduler_kwargs={"dashboard_address": ":0"},
                            silence_logs=logging.ERROR)


@contextmanager
def connect(workers: int | None = None, scheduler: str | None = None,
            timeout: float = CONNECT_TIMEOUT) -> Iterator[Any]:
    """A ``distributed.Client``: on a new LocalCluster of ``workers`` processes, or on the
    cluster at ``scheduler``. The client (and the LocalCluster) is closed on leaving,
    whether by return, error or KeyboardInterrupt.

    Raises
    ------
    BackendError
        The scheduler cannot be reached within ``timeout`` seconds.
    """
    from distributed import Client

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as e:
            raise BackendError(f"scheduler {scheduler!r}: cannot connect within {timeout:g} s "
                               f"({type(e).__name__}); expected the address of a running Dask "
                               "scheduler, e.g. tcp://host:8786") from None
        try:
            yield client
        finally:
            client.close()
        return
    cluster = local_cluster(workers or 1)
    try:
        client = Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def _check(workers: int | None, scheduler: str | None, max_in_flight: int | None) -> None:
    if workers is not None and scheduler is not None:
        raise ValueError(f"workers={workers} and scheduler={scheduler!r}: expected one of them")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers={workers!r}: expected a whole number of at least 1")
    if max_in_flight is not None and max_in_flight < 1:
        raise ValueError(f"max_in_flight={max_in_flight!r}: expected at least 1")


def _run_dask(client: Any, fn: ChunkFn, plan: ChunkPlan, sink: Sink,
              progress: Callable[[int, int], None] | None, max_in_flight: int | None) -> None:
    """Submit chunk tasks, at most ``max_in_flight`` at a time, and store each as it ends."""
    from distributed import as_completed

    write = sink.writer()  # picklable: workers write (Zarr); None: results come back
    if max_in_flight is None:
        threads = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
        max_in_flight = 2 * max(threads, 1)
    index: dict[str, int] = {}
    futures: dict[str, Any] = {}
    pending = iter(range(plan.chunks))
    running = as_completed(loop=client.loop)

    def submit(i: int) -> None:
        if write is None:
            future = client.submit(fn, i, pure=False)
        else:
            future = client.submit(_compute_and_write, fn, write, i, plan.block(i), pure=False)
        index[future.key] = i
        futures[future.key] = future
        running.add(future)

    try:
        for _ in range(min(max_in_flight, plan.chunks)):
            submit(next(pending))
        done = 0
        for future in running:
            i = index.pop(future.key)
            futures.pop(future.key)
            result = future.result()  # re-raises the chunk function's error
            if write is None:
                sink.write(i, plan.block(i), result)
            del result
            future.release()
            done += 1
            if progress is not None:
                progress(done, plan.chunks)
            nxt = next(pending, None)
            if nxt is not None:
                submit(nxt)
    except BaseException:
        running.clear()
        with suppress(Exception):  # the client may be going down already
            client.cancel(list(futures.values()))
        raise


def map_chunks(fn: ChunkFn, plan: ChunkPlan, *, sink: Sink,
               workers: int | None = None, scheduler: str | None = None,
               progress: Callable[[int, int], None] | None = None,
               max_in_flight: int | None = None, timeout: float = CONNECT_TIMEOUT) -> Any:
    """Evaluate ``fn`` on every chunk of ``plan`` and store the results through ``sink``.

    Parameters
    ----------
    fn : callable
        ``fn(i) -> {name: array}``: chunk ``i``, each array of shape
        ``plan.block_shape_of(i) + trailing`` (e.g. a trailing ``mode`` axis). Its output
        must depend on nothing but ``i``. For Dask it must be picklable: a top-level
        function or a ``functools.partial`` of one, importable by the workers.
    plan : ChunkPlan
        The chunks of the grid.
    sink : Sink
        Where results go: :class:`~cellact.backends.store.MemorySink`,
        :class:`~cellact.backends.store.NetCDFSink` or
        :class:`~cellact.backends.store.ZarrSink`.
    workers : int, optional
        Run on a new LocalCluster of this many worker processes, one thread each.
    scheduler : str, optional
        Run on the existing cluster at this address, e.g. ``"tcp://10.0.0.5:8786"``.
        With a Zarr sink the workers write the store themselves: its path must be the same
        folder on every worker (a shared filesystem).
    progress : callable, optional
        ``progress(done, total)`` after each chunk is stored.
    max_in_flight : int, optional
        Chunks submitted and not yet stored, at most (default: twice the worker threads),
        so that results never pile up in memory.
    timeout : float
        Seconds to wait for ``scheduler``.

    Returns
    -------
    object
        ``sink.commit()``: an ``xarray.Dataset`` (memory, NetCDF; lazy for Zarr).

    Raises
    ------
    BackendError
        The scheduler cannot be reached. Any error of ``fn`` is raised as it is, after the
        cluster is closed and the sink has removed what it wrote.
    """
    _check(workers, scheduler, max_in_flight)
    try:
        sink.open(plan)
        if workers is None and scheduler is None:
            for i in range(plan.chunks):
                region = plan.block(i)
                sink.write(i, region, fn(i))
                if progress is not None:
                    progress(i + 1, plan.chunks)
        else:
            # the cluster is closed before the sink aborts: no worker still writes
            with connect(workers, scheduler, timeout) as client:
                _run_dask(client, fn, plan, sink, progress, max_in_flight)
        return sink.commit()
    except BaseException:
        sink.abort()
        raise

