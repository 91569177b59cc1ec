r"""Natural frequencies and zeros of many designs at once, at rest (derived formulation).

The same unit matrices as the chain model (:func:`cellact.dynamics.parameters.
cell_matrices`), over a batch of designs (:class:`~cellact.design.batch.DesignBatch`):

* a chain with no load is uniform: its modes and zeros come in closed form
  (:mod:`cellact.dynamics.uniform_chain`), O(K) per design for the lowest K, any N;
* with a load (the flapping wing of eq. 16, a mass, a spring, a chain of masses) the
  junction matrices of the whole small chain are assembled for every design,
  shape ``(B, n, n)`` with n = 2N + the load's masses, and solved as one batched
  symmetric eigenproblem: :math:`M = LL^T`, eigenvalues of :math:`L^{-1}KL^{-T}`.

The zeros are those of the top output's response to the sources f0: in a chain of alike
units at rest the sources' forces cancel at every inner junction and act on the top
junction alone, so the zeros are the natural frequencies with the top held.
"""

from __future__ import annotations

import math
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from cellact.design.batch import DesignBatch
from cellact.design.chain import Design
from cellact.dynamics.chain import load_stamps
from cellact.dynamics.parameters import unit_cell, unit_parameters
from cellact.dynamics.uniform_chain import chain_eigenvalues

__all__ = ["natural_frequencies", "output_zeros", "frequencies_and_zeros", "junction_matrices",
           "DENSE_BATCH_LIMIT"]

Array = NDArray[np.float64]

#: Largest loaded chain (coordinates) solved densely per design in a batch.
DENSE_BATCH_LIMIT = 64


def natural_frequencies(design: Design | DesignBatch, modes: int) -> Array:
    """The lowest ``modes`` natural frequencies of every design, Hz, shape ``(B, modes)``.

    NaN past a design's last mode (a single unit has two).
    """
    return frequencies_and_zeros(design, modes, 0)[0]


def output_zeros(design: Design | DesignBatch, count: int) -> Array:
    """The lowest ``count`` zeros of the top output's response to the sources, Hz,
    ``(B, count)``: the natural frequencies with the top junction held."""
    return frequencies_and_zeros(design, 0, count)[1]


def frequencies_and_zeros(design: Design | DesignBatch, modes: int, zeros: int
                          ) -> tuple[Array, Array]:
    """The lowest ``modes`` natural frequencies and ``zeros`` zeros of every design, Hz,
    shapes ``(B, modes)`` and ``(B, zeros)``, from one evaluation of the unit cell."""
    batch = design if isinstance(design, DesignBatch) else DesignBatch(design)
    cell = unit_cell(unit_parameters(batch, drive=False))
    return (_frequencies(batch, cell, modes, "free"),
            _frequencies(batch, cell, zeros, "clamped"))


def _frequencies(batch: DesignBatch, cell: Any, count: int, top: str) -> Array:
    if count == 0:
        return np.empty((batch.size, 0))
    units = batch.chain.units
    if batch.load is None:
        lam, _ = chain_eigenvalues(cell, units, count, top)
        lam = np.broadcast_to(lam, (batch.size, count))
    else:
        m_cell = np.broadcast_to(cell.mass(), (batch.size, 3, 3))
        k_cell = np.broadcast_to(cell.stiffness(), (batch.size, 3, 3))
        units = np.broadcast_to(np.asarray(units), (batch.size,))
        lam = np.full((batch.size, count), np.nan)
        for n in np.unique(units):
            rows = np.flatnonzero(units == n)
            mass, stiffness = junction_matrices(batch, int(n), m_cell[rows], k_cell[rows], rows)
            if top == "clamped":  # hold the top junction, z[2N-2]
                keep = np.delete(np.arange(mass.shape[-1]), 2 * int(n) - 2)
                mass, stiffness = (x[:, keep][:, :, keep] for x in (mass, stiffness))
            w2 = _symmetric_eigenvalues(mass, stiffness)[:, :count]
            lam[rows, :w2.shape[1]] = w2
    return np.sqrt(np.clip(lam, 0.0, None)) / (2 * math.pi)


def junction_matrices(batch: DesignBatch, units: int, m_cell: Array, k_cell: Array,
                      rows: NDArray[np.intp]) -> tuple[Array, Array]:
    """Dense M and K in junction coordinates of the designs ``rows`` (all with ``units``
    units), shape ``(len(rows), n, n)``: the units' cells, the load's rigid mass at the
    top and its network (:func:`cellact.dynamics.chain.load_stamps`)."""
    net = batch.load.network() if batch.load is not None else None
    extra = 0 if net is None else len(net.chain)
    n = 2 * units + extra
    if n > DENSE_BATCH_LIMIT:
        from cellact.errors import ModelError

        raise ModelError(f"a loaded chain of {units} units has {n} coordinates; the batched "
                         f"dense solve takes up to {DENSE_BATCH_LIMIT}")
    size = len(rows)
    mass = np.zeros((size, n + 2, n + 2))  # two extra rows and columns stand for Y_1 = 0
    stiffness = np.zeros_like(mass)
    for i in range(units):
        at = np.array([2 * i, 2 * i + 2, 2 * i + 3])  # Y_i, Y_{i+1}, y_pi, shifted by 2
        mass[:, at[:, None], at[None, :]] += m_cell
        stiffness[:, at[:, None], at[None, :]] += k_cell
    mass, stiffness = mass[:, 2:, 2:], stiffness[:, 2:, 2:]
    if net is not None:
        top = 2 * units - 2
        mass[:, top, top] += _pick(net.lever**2 * net.mass, rows)
        for j, (mj, _, _) in enumerate(net.chain):
            mass[:, 2 * units + j, 2 * units + j] += _pick(mj, rows)
        for row, col, k_value, _ in load_stamps(net, units):
            stiffness[:, row, col] += _pick(k_value, rows)
    return mass, stiffness


def _pick(value: Any, rows: NDArray[np.intp]) -> Any:
    """The batch value of the designs ``rows`` (a float stays a float)."""
    value = np.asarray(value)
    return value[rows] if value.ndim else value


def _symmetric_eigenvalues(mass: Array, stiffness: Array) -> Array:
    """Ascending eigenvalues of K z = λ M z for a batch, (B, n): M = L Lᵀ,
    eigenvalues of L⁻¹ K L⁻ᵀ."""
    chol = np.linalg.cholesky(mass)
    a = np.linalg.solve(chol, np.linalg.solve(chol, stiffness).transpose(0, 2, 1))
    return cast(Array, np.linalg.eigvalsh(0.5 * (a + a.transpose(0, 2, 1))))
