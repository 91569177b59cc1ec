"""How a grid of designs is cut into chunks: rectangular blocks, contiguous in flat index.

A grid of shape ``(n_0, …, n_k)`` in C order is cut along one axis ``j``: every chunk is a
block of shape ``(1, …, 1, r, n_{j+1}, …, n_k)``, so it is one run ``[start, stop)`` of the
flat index and one region of the grid at the same time. The boundaries depend on the grid
shape and the target alone, never on the backend or the number of workers; that is what
makes the results of every backend the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["ChunkPlan", "DEFAULT_TARGET"]

#: Designs per chunk: a Dask task costs about 1 ms, a chunk of 10⁵ designs far more.
DEFAULT_TARGET = 100_000


def _step(n: int, least: int) -> int:
    """Smallest ``r >= least`` whose blocks along an axis of ``n`` all have ``>= least`` rows.

    The last block holds ``n % r`` rows when ``r`` does not divide ``n``; that remainder must
    be zero or at least ``least``. ``r = n`` (one block) always qualifies.
    """
    r = least
    while r < n and 0 < n % r < least:
        r += 1
    return min(r, n)


@dataclass(frozen=True)
class ChunkPlan:
    """The chunks of a C-ordered grid of ``shape``, each of at least ``target`` designs.

    Parameters
    ----------
    shape : tuple of int
        Lengths of the grid's axes (a 1-D sample is a grid of one axis), each ``>= 1``.
    target : int
        Least number of designs in a chunk; a grid smaller than this is one chunk.

    Attributes
    ----------
    axis : int
        The axis ``j`` along which the grid is cut: the deepest axis for which the axes
        from ``j`` on hold at least ``target`` designs (0 when the grid is one chunk).
    step : int
        ``r``, rows of axis ``j`` in a block: the smallest for which every block, the last
        one included, holds at least ``target`` designs. A block then holds fewer than
        ``2 * target`` designs when the cut divides well, and rarely more than 4 times;
        in the worst case (``target`` just above the designs of a row, and an axis length
        ``n`` with ``n - 1`` divisible by every small number, e.g. 2521) about 10 times.
    block_shape : tuple of int
        ``(1, …, 1, r, n_{j+1}, …, n_k)``: the shape of every block but the last ones
        along ``j``, which may be shorter. Also the Zarr chunk shape of a stored result.
    chunks : int
        Number of chunks.

    Examples
    --------
    >>> plan = ChunkPlan((1000, 1000))
    >>> plan.chunks, plan.block_shape, plan.block(3), plan.flat(3)
    (10, (100, 1000), (slice(300, 400, None), slice(0, 1000, None)), (300000, 400000))
    """

    shape: tuple[int, ...]
    target: int = DEFAULT_TARGET
    axis: int = field(init=False)
    step: int = field(init=False)
    block_shape: tuple[int, ...] = field(init=False)
    chunks: int = field(init=False)

    def __post_init__(self) -> None:
        shape = tuple(int(n) for n in self.shape)
        if not shape or any(n < 1 for n in shape):
            raise ValueError(f"grid shape {self.shape!r}: expected one or more axis lengths "
                             "of at least 1")
        if int(self.target) < 1:
            raise ValueError(f"chunk target {self.target!r}: expected a positive number of "
                             "designs")
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "target", int(self.target))
        # suffix[j] = n_j · … · n_k (designs in the axes from j on); suffix[k + 1] = 1
        suffix = [1] * (len(shape) + 1)
        for j in range(len(shape) - 1, -1, -1):
            suffix[j] = suffix[j + 1] * shape[j]
        if suffix[0] <= self.target:  # the whole grid is one chunk
            axis, step = 0, shape[0]
        else:
            axis = max(j for j in range(len(shape)) if suffix[j] >= self.target)
            step = _step(shape[axis], math.ceil(self.target / suffix[axis + 1]))
        block = (1,) * axis + (step,) + shape[axis + 1:]
        object.__setattr__(self, "axis", axis)
        object.__setattr__(self, "step", step)
        object.__setattr__(self, "block_shape", block)
        # blocks along the cut axis, times every index of the axes before it
        per_row = math.ceil(shape[axis] / step)
        object.__setattr__(self, "chunks", math.prod(shape[:axis]) * per_row)

    @property
    def size(self) -> int:
        """Number of designs in the grid."""
        return math.prod(self.shape)

    def _check(self, i: int) -> int:
        i = int(i)
        if not 0 <= i < self.chunks:
            raise IndexError(f"chunk {i}: expected 0 <= i < {self.chunks}")
        return i

    def block(self, i: int) -> tuple[slice, ...]:
        """The region of chunk ``i`` in the grid: one slice per axis."""
        i = self._check(i)
        per_row = math.ceil(self.shape[self.axis] / self.step)
        outer, inner = divmod(i, per_row)
        # index of the chunk in the axes before the cut axis (C order)
        lead: list[slice] = []
        for n in reversed(self.shape[:self.axis]):
            outer, k = divmod(outer, n)
            lead.append(slice(k, k + 1))
        start = inner * self.step
        cut = slice(start, min(start + self.step, self.shape[self.axis]))
        return (*reversed(lead), cut, *(slice(0, n) for n in self.shape[self.axis + 1:]))

    def block_shape_of(self, i: int) -> tuple[int, ...]:
        """Shape of chunk ``i``'s region (the last blocks along the cut axis may be shorter)."""
        return tuple(s.stop - s.start for s in self.block(i))

    def flat(self, i: int) -> tuple[int, int]:
        """The run ``[start, stop)`` of chunk ``i`` in the grid's C-ordered flat index."""
        region = self.block(i)
        start = 0
        for s, n in zip(region, self.shape, strict=True):
            start = start * n + s.start
        return start, start + math.prod(self.block_shape_of(i))
