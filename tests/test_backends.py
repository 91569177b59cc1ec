"""The scale-out backends: chunk plans, sinks, and in-process against Dask, bit for bit.

A real LocalCluster of two worker processes (one for the module) and real files; the chunk
function is :func:`cellact.backends.synthetic.synthetic_chunk`, deterministic numerics from
the grid indices. The chunk functions defined here are imported by the workers by module
name (the workers inherit the test process's ``sys.path``).
"""

from __future__ import annotations

import functools
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cellact.backends import (
    ChunkPlan,
    MemorySink,
    NetCDFSink,
    ZarrSink,
    is_cellact_result,
    map_chunks,
)
from cellact.backends.run import local_cluster
from cellact.backends.synthetic import synthetic_chunk, synthetic_schema
from cellact.errors import BackendError, CellactError

# a grid of 4 × 30 × 17 = 2,040 designs in chunks of at least 100: 20 chunks of (1, 6, 17)
SHAPE = (4, 30, 17)
PLAN = ChunkPlan(SHAPE, target=100)
SCHEMA = synthetic_schema(SHAPE, modes=3)
CHUNK = functools.partial(synthetic_chunk, plan=PLAN, modes=3)


def shuffled_chunk(i: int, plan: ChunkPlan, modes: int) -> dict[str, np.ndarray]:
    """The synthetic chunk after a delay that makes chunks finish out of order."""
    time.sleep(0.02 * ((7 * i) % 5))
    return synthetic_chunk(i, plan, modes)


def failing_chunk(i: int, plan: ChunkPlan, bad: int) -> dict[str, np.ndarray]:
    """The synthetic chunk, except chunk ``bad``, which raises."""
    if i == bad:
        raise ArithmeticError(f"chunk {i} failed on purpose")
    return synthetic_chunk(i, plan, 3)


def wrong_shape_chunk(i: int, plan: ChunkPlan) -> dict[str, np.ndarray]:
    """The synthetic chunk with one mode too few."""
    out = synthetic_chunk(i, plan, 3)
    out["natural_frequency"] = out["natural_frequency"][..., :2]
    return out


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of two worker processes, one thread each; its scheduler address."""
    with local_cluster(2) as c:
        yield c.scheduler_address


def files(root: Path) -> dict[str, bytes]:
    """Every file under ``root`` by relative path, with its bytes."""
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


# ---- the plan ---------------------------------------------------------------------------

@st.composite
def grids(draw):
    """A shape of 1 to 4 axes and a target that cuts it into at most a few hundred chunks."""
    shape = tuple(draw(st.lists(st.integers(1, 30), min_size=1, max_size=4)))
    size = math.prod(shape)
    return shape, draw(st.integers(max(1, size // 300), 2 * size))


@settings(max_examples=200, deadline=None)
@given(grid=grids())
def test_plan_covers_the_grid_once_in_flat_order(grid):
    shape, target = grid
    plan = ChunkPlan(shape, target)
    size = math.prod(shape)
    flat = np.arange(size).reshape(shape)  # flat index of every design
    seen = np.zeros(shape, dtype=int)
    stop = 0
    for i in range(plan.chunks):
        region = plan.block(i)
        start, end = plan.flat(i)
        assert start == stop  # chunks follow one another in flat index
        np.testing.assert_array_equal(flat[region].ravel(), np.arange(start, end))
        seen[region] += 1
        n = end - start
        assert plan.block_shape_of(i) == flat[region].shape
        if size >= target:
            assert target <= n <= 12 * target
        else:
            assert plan.chunks == 1 and n == size
        # every block is the plan's block shape, cut short at the end of the cut axis
        assert all(b <= s for b, s in zip(plan.block_shape_of(i), plan.block_shape,
                                          strict=True))
        stop = end
    assert stop == size
    np.testing.assert_array_equal(seen, 1)


@pytest.mark.parametrize(("shape", "target", "chunks", "block"), [
    ((1000, 1000), 100_000, 10, (100, 1000)),
    ((10**8,), 100_000, 1000, (100_000,)),
    ((50, 40), 100_000, 1, (50, 40)),  # smaller than the target: one chunk
    # 2 rows of 50,000 would leave a last block of 1 row, under the target: all 3 rows
    ((7, 3, 50_000), 100_000, 7, (1, 3, 50_000)),
    ((10, 1000, 30), 100_000, 2, (5, 1000, 30)),  # 4 rows would leave 2: 5 rows
    ((350_000,), 100_000, 3, (116_667,)),  # the last block has 116,666
])
def test_plan_examples(shape, target, chunks, block):
    plan = ChunkPlan(shape, target)
    assert (plan.chunks, plan.block_shape) == (chunks, block)


@pytest.mark.parametrize(("shape", "target", "message"), [
    ((), 10, "expected one or more axis lengths"),
    ((3, 0), 10, r"grid shape \(3, 0\)"),
    ((3,), 0, "chunk target 0"),
])
def test_plan_bad_input(shape, target, message):
    with pytest.raises(ValueError, match=message):
        ChunkPlan(shape, target)


# ---- in-process ---------------------------------------------------------------------------

def test_serial_memory_result_and_progress():
    calls = []
    ds = map_chunks(CHUNK, PLAN, sink=MemorySink(SCHEMA),
                    progress=lambda done, total: calls.append((done, total)))
    assert calls == [(k, PLAN.chunks) for k in range(1, PLAN.chunks + 1)]
    assert ds.natural_frequency.shape == (*SHAPE, 3)
    assert ds.natural_frequency.attrs["units"] == "Hz"
    # the same as one chunk over the whole grid
    whole = ChunkPlan(SHAPE, target=10**9)
    ref = synthetic_chunk(0, whole, 3)
    for name, a in ref.items():
        np.testing.assert_array_equal(ds[name].values, a)
    valid = ds.valid.values
    assert 0 < valid.sum() < valid.size  # some points masked
    assert np.isnan(ds.stroke.values[~valid]).all()


def test_wrong_chunk_shape_is_named():
    plan = PLAN
    with pytest.raises(ValueError, match=r"chunk 0: 'natural_frequency' has shape "
                                         r"\(1, 6, 17, 2\); expected \(1, 6, 17, 3\)"):
        map_chunks(functools.partial(wrong_shape_chunk, plan=plan), plan,
                   sink=MemorySink(SCHEMA))


def test_workers_and_scheduler_together_refused():
    with pytest.raises(ValueError, match="expected one of them"):
        map_chunks(CHUNK, PLAN, sink=MemorySink(SCHEMA), workers=2, scheduler="tcp://x:1")


def test_import_is_cheap():
    code = ("import sys, cellact.backends; "
            "print([m for m in ('dask', 'distributed', 'xarray', 'zarr') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


# ---- every backend, the same bytes ----------------------------------------------------------

def test_netcdf_identical_serial_workers_scheduler(tmp_path, cluster):
    paths = [tmp_path / f"{name}.nc" for name in ("serial", "workers", "scheduler")]
    serial = map_chunks(CHUNK, PLAN, sink=NetCDFSink(paths[0], SCHEMA))
    calls = []
    map_chunks(CHUNK, PLAN, sink=NetCDFSink(paths[1], SCHEMA), workers=2,
               progress=lambda done, total: calls.append((done, total)))
    assert calls == [(k, PLAN.chunks) for k in range(1, PLAN.chunks + 1)]
    shuffled = functools.partial(shuffled_chunk, plan=PLAN, modes=3)
    on_cluster = map_chunks(shuffled, PLAN, sink=NetCDFSink(paths[2], SCHEMA),
                            scheduler=cluster, max_in_flight=3)
    assert serial.identical(on_cluster)
    data = [p.read_bytes() for p in paths]
    assert data[0] == data[1] == data[2]
    assert leftovers(tmp_path) == ["scheduler.nc", "serial.nc", "workers.nc"]  # no temp files

    import xarray as xr

    with xr.open_dataset(paths[0], engine="scipy") as back:
        np.testing.assert_array_equal(back.natural_frequency.values,
                                      serial.natural_frequency.values)  # NaN where NaN


def test_zarr_identical_serial_and_cluster(tmp_path, cluster):
    import xarray as xr

    calls = []
    serial = map_chunks(CHUNK, PLAN, sink=ZarrSink(tmp_path / "serial.zarr", SCHEMA))
    shuffled = functools.partial(shuffled_chunk, plan=PLAN, modes=3)
    on_cluster = map_chunks(shuffled, PLAN, sink=ZarrSink(tmp_path / "cluster.zarr", SCHEMA),
                            scheduler=cluster, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(k, PLAN.chunks) for k in range(1, PLAN.chunks + 1)]
    assert files(tmp_path / "serial.zarr") == files(tmp_path / "cluster.zarr")
    assert leftovers(tmp_path) == ["cluster.zarr", "serial.zarr"]
    assert is_cellact_result(tmp_path / "serial.zarr")
    # Zarr chunks are the plan's blocks; the values are those of the memory sink
    assert on_cluster.natural_frequency.encoding["chunks"] == (*PLAN.block_shape, 3)
    memory = map_chunks(CHUNK, PLAN, sink=MemorySink(SCHEMA))
    loaded = serial.load()
    assert loaded.attrs.pop("cellact_result") == "sweep"
    assert loaded.identical(memory)
    with xr.open_zarr(tmp_path / "cluster.zarr") as back:  # no warning: consolidated
        assert back.identical(on_cluster)


# ---- errors leave nothing behind -------------------------------------------------------------

def test_unreachable_scheduler_fails_fast(tmp_path):
    target = tmp_path / "out.zarr"
    t = time.perf_counter()
    with pytest.raises(BackendError, match=r"^scheduler 'tcp://127.0.0.1:9': cannot connect "
                                           r"within 1 s") as err:
        map_chunks(CHUNK, PLAN, sink=ZarrSink(target, SCHEMA), scheduler="tcp://127.0.0.1:9",
                   timeout=1.0)
    assert time.perf_counter() - t < 5.0
    assert "\n" not in str(err.value)
    assert isinstance(err.value, CellactError) and isinstance(err.value, OSError)
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("where", ["serial", "cluster"])
def test_failing_chunk_leaves_nothing(tmp_path, cluster, where):
    fn = functools.partial(failing_chunk, plan=PLAN, bad=5)
    kwargs = {"scheduler": cluster} if where == "cluster" else {}
    # on a cluster distributed sometimes hands the worker's error back as a plain Exception
    # carrying its text (seen about one run in three): the text, not the type, is the contract
    raised = ArithmeticError if where == "serial" else Exception
    for sink in (ZarrSink(tmp_path / "out.zarr", SCHEMA), NetCDFSink(tmp_path / "out.nc", SCHEMA)):
        with pytest.raises(raised, match="chunk 5 failed on purpose"):
            map_chunks(fn, PLAN, sink=sink, **kwargs)
    assert leftovers(tmp_path) == []


def test_existing_zarr_path_refused_unless_earlier_result_and_overwrite(tmp_path):
    other = tmp_path / "data.zarr"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    for overwrite in (False, True):
        with pytest.raises(BackendError, match="exists and is not a cellact result"):
            ZarrSink(other, SCHEMA, overwrite=overwrite)
    assert (other / "keep.txt").read_text() == "mine"
    plain = tmp_path / "file.zarr"
    plain.write_text("not a store")
    with pytest.raises(BackendError, match="is not a cellact result"):
        ZarrSink(plain, SCHEMA, overwrite=True)

    earlier = tmp_path / "out.zarr"
    map_chunks(CHUNK, PLAN, sink=ZarrSink(earlier, SCHEMA))
    with pytest.raises(BackendError, match=r"exists \(an earlier cellact result\)"):
        ZarrSink(earlier, SCHEMA)
    small = ChunkPlan((5,), target=2)
    again = map_chunks(functools.partial(synthetic_chunk, plan=small, modes=3), small,
                       sink=ZarrSink(earlier, synthetic_schema((5,), 3), overwrite=True))
    assert again.natural_frequency.shape == (5, 3)
    assert leftovers(tmp_path) == ["data.zarr", "file.zarr", "out.zarr"]


def test_missing_output_folder_refused_before_work(tmp_path):
    for sink in (NetCDFSink, ZarrSink):
        with pytest.raises(BackendError, match="does not exist; expected an existing folder"):
            sink(tmp_path / "nowhere" / "out", SCHEMA)


def test_interrupt_closes_the_cluster_and_leaves_nothing(tmp_path, cluster):
    import psutil

    def interrupt(done, total):
        if done == 3:
            raise KeyboardInterrupt

    before = {p.pid for p in psutil.Process().children(recursive=True)}
    with pytest.raises(KeyboardInterrupt):
        map_chunks(CHUNK, PLAN, sink=ZarrSink(tmp_path / "out.zarr", SCHEMA), workers=2,
                   progress=interrupt)
    assert leftovers(tmp_path) == []
    deadline = time.monotonic() + 5.0  # the cluster's worker processes end
    while time.monotonic() < deadline:
        alive = [p for p in psutil.Process().children(recursive=True)
                 if p.pid not in before and p.is_running() and p.status() != "zombie"]
        if not alive:
            break
        time.sleep(0.05)
    assert not alive


@pytest.mark.parametrize("address", ["nonsense://x", "tcp://no-such-host.invalid:8786"])
def test_bad_scheduler_address_is_one_line(address):
    with pytest.raises(BackendError, match=f"^scheduler '{address}': cannot connect"):
        map_chunks(CHUNK, PLAN, sink=MemorySink(SCHEMA), scheduler=address, timeout=0.5)
