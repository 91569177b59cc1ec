"""A synthetic chunk function of realistic cost, to measure and test the backends alone.

It stands in for the physics: deterministic closed-form "frequencies" and a "stroke" of
every design of a grid, from the design's grid indices alone, at about the cost per design
of the batched engine with statics (about 1 µs on one core with the default
``passes=48``, i.e. 10⁶ designs/s), with a mask of "invalid" points. Being a
top-level function of an installed module, it pickles by reference and every Dask worker
can import it.
"""

from __future__ import annotations

import numpy as np

from cellact.backends.plan import ChunkPlan
from cellact.backends.schema import Schema

__all__ = ["synthetic_chunk", "synthetic_schema"]


def synthetic_schema(shape: tuple[int, ...], modes: int = 4) -> Schema:
    """The layout of :func:`synthetic_chunk`'s result over a grid of ``shape``."""
    dims = tuple(f"x{a}" for a in range(len(shape)))
    coords: dict[str, tuple] = {d: (d, (np.arange(n) + 0.5) / n, {"units": "1"})
                                for d, n in zip(dims, shape, strict=True)}
    coords["mode"] = ("mode", np.arange(1, modes + 1))
    variables = {
        "natural_frequency": ((*dims, "mode"), "f8", {"units": "Hz"}),
        "stroke": (dims, "f8", {"units": "m"}),
        "valid": (dims, "bool", {}),
    }
    return Schema(dims, variables, coords=coords, attrs={"design": "synthetic"})


def synthetic_chunk(i: int, plan: ChunkPlan, modes: int = 4, passes: int = 48) \
        -> dict[str, np.ndarray]:
    """Chunk ``i`` of ``plan``: ``natural_frequency`` (block + (modes,)), ``stroke`` and
    ``valid`` (block); NaN where not valid. ``passes`` scales the cost per design."""
    start, stop = plan.flat(i)
    block = plan.block_shape_of(i)
    index = np.unravel_index(np.arange(start, stop), plan.shape)  # ndim × (n,)
    x = [(k + 0.5) / n for k, n in zip(index, plan.shape, strict=True)]  # each (n,) in (0, 1)
    stiffness = np.asarray(1.0 + sum((a + 1) * xa for a, xa in enumerate(x)))  # (n,)
    mass = np.asarray(1.0 + sum(np.sin((a + 2) * xa) ** 2 for a, xa in enumerate(x)))  # (n,)
    acc = np.zeros_like(stiffness)
    for p in range(passes):  # the cost of the physics, per design
        acc += np.cos(stiffness * (p + 1)) * np.exp(-mass / (p + 1))
    order = np.arange(1, modes + 1)  # (modes,)
    w2 = (stiffness / mass)[:, None] * order**2 * (1.0 + 0.01 * np.tanh(acc))[:, None]
    freq = np.sqrt(w2) / (2 * np.pi)  # (n, modes)
    stroke = 1e-3 * np.abs(acc) / passes  # (n,)
    valid = stroke > 1e-5  # (n,)
    freq[~valid] = np.nan
    stroke[~valid] = np.nan
    return {"natural_frequency": freq.reshape(*block, modes), "stroke": stroke.reshape(block),
            "valid": valid.reshape(block)}
