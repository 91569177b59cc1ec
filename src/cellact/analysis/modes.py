r"""Natural modes and transmission zeros of a linear model.

All modes come from the standard symmetric problem
:math:`L^{-1} K L^{-T} w = \omega^2 w` with :math:`M = L L^T` the banded Cholesky factor
(the junction-coordinate M is banded), which is cheaper than the generalized dense
problem. The lowest k modes of long chains come from shift-invert Lanczos at σ = 0
(``scipy.sparse.linalg.eigsh``) with a sparse factorisation of K: no dense matrix and
no O(N³) work. Zeros of an input-output pair are the finite generalized eigenvalues
:math:`\lambda = \omega^2` of the pencil :math:`\begin{bmatrix}K & b\\ c & 0\end{bmatrix} -
\lambda\begin{bmatrix}M & 0\\0 & 0\end{bmatrix}` (Rosenbrock's system matrix).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sps
import scipy.sparse.linalg as spl
from numpy.typing import NDArray

from cellact.dynamics.linear import LinearModel
from cellact.errors import ModelError

__all__ = ["Mode", "ModesResult", "natural_modes", "transmission_zeros", "analyze_modes",
           "DENSE_LIMIT"]

Array = NDArray[np.float64]

#: Up to this many coordinates every mode and zero is computed densely.
DENSE_LIMIT = 2400


@dataclass(frozen=True)
class Mode:
    """One natural mode.

    Attributes
    ----------
    number : int
        1 for the lowest.
    frequency_hz : float
    shape : ndarray
        Mode shape in the paper's coordinates [φ_1, y_p1, ...], scaled to a top
        output displacement of 1 (or, where the top does not move, to max |φ| = 1).
    effective_mass : float
        Modal mass referred to the top output, kg: 2T/(ω² Δr4²)... i.e. zᵀMz/(c z)²
        in true energy; infinite where the top is a node.
    description : str
        Which masses move, in or out of phase.
    """

    number: int
    frequency_hz: float
    shape: Array
    effective_mass: float
    description: str


@dataclass(frozen=True)
class ModesResult:
    """Natural frequencies, mode shapes and zeros of a model."""

    formulation: str
    convention: str
    units: int
    total_modes: int
    method: str
    natural_frequencies_hz: Array
    modes: tuple[Mode, ...]
    zeros_hz: Array
    zeros_of: str


def _banded_lower(m: sps.spmatrix) -> Array:
    """Lower banded storage (kd + 1, n) of a symmetric sparse matrix."""
    coo = sps.tril(m).tocoo()
    kd = int(np.max(coo.row - coo.col)) if coo.nnz else 0
    ab = np.zeros((kd + 1, m.shape[0]))
    ab[coo.row - coo.col, coo.col] = coo.data
    return ab


def natural_modes(model: LinearModel, lowest: int | None = None) -> tuple[Array, Array]:
    """(ω², Z): eigenvalues ascending and M-normalised eigenvectors in z, shape (n, k)."""
    n = model.ndof
    if lowest is not None and lowest < 1:
        raise ModelError(f"--lowest {lowest}: expected a positive whole number")
    if lowest is None or lowest >= n - 1 or n <= 64:
        if n > DENSE_LIMIT and lowest is None:
            raise ModelError(f"all {n} modes of a {model.units}-unit chain need a dense "
                             f"{n}x{n} problem; ask for the lowest few (--lowest K)")
        w2, z = _all_modes(model.mass, model.stiffness)
        k = n if lowest is None else min(lowest, n)
        return w2[:k], z[:, :k]
    w2, z = spl.eigsh(model.stiffness.tocsc(), k=lowest, M=model.mass.tocsc(), sigma=0.0,
                      which="LM")
    order = np.argsort(w2)
    w2, z = w2[order], z[:, order]
    norms = np.sqrt(np.einsum("ik,ik->k", z, model.mass @ z))
    return w2, z / norms


def _all_modes(mass: sps.spmatrix, stiffness: sps.spmatrix) -> tuple[Array, Array]:
    lower = sl.cholesky_banded(_banded_lower(mass), lower=True)
    k = stiffness.toarray()
    y, info = sl.lapack.dtbtrs(lower, k, uplo="L")  # L^-1 K
    a, info2 = sl.lapack.dtbtrs(lower, np.ascontiguousarray(y.T), uplo="L")  # L^-1 K L^-T
    if info or info2:
        raise ModelError("the mass matrix is singular")
    w2, w = sl.eigh(0.5 * (a + a.T))
    z, _ = sl.lapack.dtbtrs(lower, w, uplo="L", trans="T")  # L^-T w
    return w2, z


def transmission_zeros(model: LinearModel, input: str = "voltage", output: str = "output",
                       lowest: int | None = None) -> Array:
    """Undamped zeros ω_z (Hz, ascending) of output/input."""
    b = model.input_vector(input)
    c = model.output_vector(output)
    n = model.ndof
    if n <= DENSE_LIMIT and lowest is None or n <= 64:
        a = np.block([[model.stiffness.toarray(), b[:, None]], [c[None, :], np.zeros((1, 1))]])
        bb = np.zeros((n + 1, n + 1))
        bb[:n, :n] = model.mass.toarray()
        lam = sl.eig(a, bb, right=False)
        lam = lam[np.isfinite(lam)]
        lam = lam[(np.abs(lam.imag) <= 1e-9 * np.abs(lam)) & (lam.real > 0)].real
        zeros = np.sort(np.sqrt(lam)) / (2 * math.pi)
        return zeros if lowest is None else zeros[:lowest]
    if lowest is None:
        raise ModelError(f"the zeros of a {model.units}-unit chain need a dense problem; "
                         "ask for the lowest few (--lowest K)")
    a = sps.bmat([[model.stiffness, sps.csr_matrix(b[:, None])],
                  [sps.csr_matrix(c[None, :]), None]]).tocsc()
    bb = sps.block_diag([model.mass, sps.csr_matrix((1, 1))]).tocsc()
    lam = spl.eigs(a, k=min(lowest, n - 2), M=bb, sigma=0.0, which="LM",
                   return_eigenvectors=False)
    lam = lam[(np.abs(lam.imag) <= 1e-6 * np.abs(lam)) & (lam.real > 0)].real
    return np.sort(np.sqrt(lam)) / (2 * math.pi)


def _describe(shape_q: Array, stroke_gain: float, units: int) -> tuple[str, float]:
    phi, y = shape_q[0::2], shape_q[1::2]
    stroke = stroke_gain * phi
    tops = np.cumsum(stroke)
    bases = tops - stroke
    link2 = bases + stroke / 2
    mass = link2 + y
    scale = max(np.max(np.abs(tops)), np.max(np.abs(mass)), 1e-300)
    small = 1e-6 * scale
    same = [(abs(m) > small and abs(l2) > small and np.sign(m) == np.sign(l2))
            for m, l2 in zip(mass, link2, strict=True)]
    if all(same):
        phase = "suspended mass moves in phase with the rhombus"
    elif not any(same):
        phase = "suspended mass moves against the rhombus (opposing phase)"
    else:
        phase = "suspended masses partly in, partly against the rhombus"
    if units == 1:
        ratio = abs(mass[0]) / max(abs(tops[0]), small)
        return f"{phase}; mass/output amplitude {ratio:.3g}", float(tops[-1])
    signs = np.sign(stroke[np.abs(stroke) > small])
    nodes = int(np.count_nonzero(np.diff(signs)))
    where = ("unit strokes all in phase" if nodes == 0
             else f"{nodes} sign change(s) of unit stroke along the chain")
    return f"{phase}; {where}", float(tops[-1])


def analyze_modes(model: LinearModel, lowest: int | None = None, input: str = "voltage",
                  output: str = "output") -> ModesResult:
    """Natural frequencies, mode shapes, modal masses and zeros of ``output/input``."""
    w2, z = natural_modes(model, lowest)
    assert model.to_paper is not None
    shapes = model.to_paper @ z  # (2N, k)
    c = model.output_vector(output)
    modes = []
    for k in range(len(w2)):
        desc, top = _describe(shapes[:, k], model.stroke_gain, model.units)
        out = float(c @ z[:, k])
        scale = out if abs(out) > 1e-9 * np.max(np.abs(shapes[:, k])) * model.stroke_gain else (
            np.max(np.abs(shapes[0::2, k])))
        mass = (model.energy_factor / out**2) if abs(out) > 0 and scale == out else math.inf
        modes.append(Mode(k + 1, math.sqrt(max(w2[k], 0.0)) / (2 * math.pi),
                          shapes[:, k] / scale, float(mass), desc))
    zeros = transmission_zeros(model, input, output, lowest)
    method = ("dense (banded Cholesky reduction)" if lowest is None or len(w2) == model.ndof
              or model.ndof <= 64 else "sparse shift-invert Lanczos")
    return ModesResult(
        formulation=model.formulation, convention=model.convention, units=model.units,
        total_modes=model.ndof, method=method,
        natural_frequencies_hz=np.sqrt(np.clip(w2, 0, None)) / (2 * math.pi),
        modes=tuple(modes), zeros_hz=zeros, zeros_of=f"{output}/{input}",
    )
