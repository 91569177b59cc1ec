r"""Natural modes and transmission zeros of a linear model.

A chain of identical units with a free top has its 2N modes in closed form
(:func:`uniform_chain_modes`, O(N) for the frequencies). Any other model: all modes
from the dense generalized problem; the lowest k modes of long chains from shift-invert
Lanczos at σ = 0
(``scipy.sparse.linalg.eigsh``) with a sparse factorisation of K: no dense matrix and
no O(N³) work. Zeros of an input-output pair are the finite generalized eigenvalues
:math:`\lambda = \omega^2` of the pencil
:math:`\begin{bmatrix}K & b\\ c & 0\end{bmatrix} - \lambda\begin{bmatrix}M & 0\\0 & 0\end{bmatrix}`
(Rosenbrock's system matrix); for the lowest
few of a long chain whose input and output act on one coordinate, the modes of the model with
that coordinate clamped (:func:`transmission_zeros`). The modal basis of a deferred modal
damping term is built here (:func:`with_modal_damping`); costs in ``docs/scaling.md``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sps
import scipy.sparse.linalg as spl
from numpy.typing import NDArray

from cellact.dynamics.damping import MODAL_MARGIN, MODAL_MAX_MODES, ModalDamping
from cellact.dynamics.linear import LinearModel
from cellact.dynamics.uniform_chain import chain_eigenvalues
from cellact.errors import ModelError

__all__ = ["Mode", "ModesResult", "natural_modes", "transmission_zeros", "analyze_modes",
           "uniform_chain_modes", "uniform_chain_eigenvalues", "uniform_chain_values",
           "collocated_index", "with_modal_damping", "modal_damping_note", "DENSE_LIMIT"]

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
        Modal mass referred to the top output, kg: (true) zᵀMz / (c z)², the mass that,
        moving with the output, holds the mode's kinetic energy; infinite where the top
        is a node.
    description : str
        Which masses move, in or out of phase.
    load_shape : ndarray
        The load's coordinates ``load_1`` ... ``load_K`` (absolute displacements, m; for a
        flapping wing ``load_1`` is the wing) in the same scaling as ``shape``; empty
        without a load.
    """

    number: int
    frequency_hz: float
    shape: Array
    effective_mass: float
    description: str
    load_shape: Array = dataclasses.field(default_factory=lambda: np.zeros(0))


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


def natural_modes(model: LinearModel, lowest: int | None = None) -> tuple[Array, Array]:
    """(ω², Z): eigenvalues ascending and M-normalised eigenvectors in z, shape (n, k)."""
    n = model.ndof
    if lowest is not None and lowest < 1:
        raise ModelError(f"--lowest {lowest}: expected a positive whole number")
    if model.cell is not None:
        return uniform_chain_modes(model, lowest)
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


def uniform_chain_modes(model: LinearModel, lowest: int | None = None) -> tuple[Array, Array]:
    r"""All 2N modes of a chain of identical units with a free top, in closed form.

    The eigenvalues and wave numbers κ come from the condensed junction equations
    (:mod:`cellact.dynamics.uniform_chain`, the derivation), O(N); the shapes,
    :math:`Y_j = \sin((j-1)\kappa)` with :math:`y_{pi} = -(D_{20}Y_i + D_{21}Y_{i+1})/D_{22}`,
    normalised in closed form by :func:`uniform_chain_values`, O(N) each. Checked against
    the dense solution in the tests.
    """
    if lowest is None and model.ndof > DENSE_LIMIT:
        raise ModelError(f"all {model.ndof} mode shapes of a {model.units}-unit chain need "
                         f"{model.ndof}x{model.ndof} numbers; ask for the lowest few "
                         "(--lowest K)")
    lam, kap = uniform_chain_eigenvalues(model)
    order = np.argsort(lam)
    if lowest is not None:
        order = order[:lowest]
    lam, kap = lam[order], kap[order]
    return lam, uniform_chain_values(model, lam, kap)


def uniform_chain_eigenvalues(model: LinearModel) -> tuple[Array, Array]:
    """(λ, κ): the 2N eigenvalues ω² of a uniform chain, ascending, and the wave number of
    each (:func:`cellact.dynamics.uniform_chain.chain_eigenvalues`, the closed form the
    batched sweeps use too), O(N)."""
    assert model.cell is not None
    return chain_eigenvalues(model.cell, model.units, top="free")


def uniform_chain_values(model: LinearModel, lam: Array, kap: Array,
                         rows: NDArray[np.intp] | None = None) -> Array:
    r"""Entries ``rows`` of the M-normalised closed-form modes (λ_k, κ_k), (len(rows), K).

    In u = (Y_i, Y_{i+1}, y_pi) = T (sin((i-1)κ), sin(iκ)),
    :math:`T = [[1, 0], [0, 1], [\alpha, \gamma]]` with :math:`\alpha = -D_{20}/D_{22}`,
    :math:`\gamma = -D_{21}/D_{22}`,
    the mass norm is :math:`z^TMz = G_{00}S_{aa} + G_{11}S_{bb} + 2G_{01}S_{ab}`,
    :math:`G = T^T M_{cell} T`, with the sums over the units (κ = (2k-1)π/(2N))
    :math:`S_{aa} = \sum\sin^2((i-1)\kappa) = (N-1)/2`, :math:`S_{bb} = (N+1)/2`,
    :math:`S_{ab} = \tfrac N2\cos\kappa` (``docs/dynamics.md``, "Modes"). O(len(rows) K)
    time and memory: the values at a few rows of all 2N modes cost O(N).
    """
    assert model.cell is not None
    m, k = model.cell
    n = model.units
    rows = np.arange(2 * n) if rows is None else np.asarray(rows, dtype=int)
    d22 = k[2, 2] - lam * m[2, 2]
    alpha = -(k[2, 0] - lam * m[2, 0]) / d22
    gamma = -(k[2, 1] - lam * m[2, 1]) / d22
    g00 = m[0, 0] + 2 * alpha * m[0, 2] + alpha**2 * m[2, 2]
    g11 = m[1, 1] + 2 * gamma * m[1, 2] + gamma**2 * m[2, 2]
    g01 = m[0, 1] + alpha * m[2, 1] + gamma * m[0, 2] + alpha * gamma * m[2, 2]
    norm = np.sqrt(g00 * (n - 1) / 2 + g11 * (n + 1) / 2 + g01 * n * np.cos(kap))
    unit = rows[:, None] // 2 + 1                                  # i of Y_{i+1} or y_pi
    top = np.sin(unit * kap[None, :])                              # Y_{i+1}
    y = alpha * np.sin((unit - 1) * kap[None, :]) + gamma * top    # y_pi
    return np.where(rows[:, None] % 2 == 0, top, y) / norm


def _all_modes(mass: sps.spmatrix, stiffness: sps.spmatrix) -> tuple[Array, Array]:
    """Every mode of a general model: the dense generalized problem (LAPACK)."""
    return sl.eigh(stiffness.toarray(), mass.toarray())


def transmission_zeros(model: LinearModel, input: str = "voltage", output: str = "output",
                       lowest: int | None = None) -> Array:
    """Undamped zeros ω_z (Hz, ascending) of output/input.

    Small models: the dense pencil. The lowest few of a long chain: when b and c act on
    one and the same coordinate (the derived formulation's force input and top output:
    all units alike, the sources cancel at the inner junctions, b ∝ e_top; checked here,
    not assumed), the zeros are the natural frequencies of the model with that coordinate
    clamped: in closed form for a uniform chain clamped at its top
    (:func:`cellact.dynamics.uniform_chain.chain_eigenvalues`), otherwise a banded problem
    for shift-invert Lanczos. Any other pair: the sparse pencil.
    """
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
        # the pencil's infinite eigenvalues can come out as huge finite ones: drop them
        w_max = float(np.max(np.abs(sl.eigvals(model.stiffness.toarray(),
                                               model.mass.toarray()))))
        lam = lam[lam < 1e8 * w_max]
        zeros = np.sort(np.sqrt(lam)) / (2 * math.pi)
        return zeros if lowest is None else zeros[:lowest]
    if lowest is None:
        raise ModelError(f"the zeros of a {model.units}-unit chain need a dense problem; "
                         "ask for the lowest few (--lowest K)")
    index = collocated_index(b, c)
    if index is not None and model.cell is not None and index == 2 * model.units - 2:
        lam, _ = chain_eigenvalues(model.cell, model.units, lowest=lowest, top="clamped")
        lam = lam[np.isfinite(lam)]
        return np.sqrt(np.clip(lam, 0.0, None)) / (2 * math.pi)
    if index is not None:
        keep = np.delete(np.arange(n), index)
        k_r = model.stiffness.tocsr()[keep][:, keep].tocsc()
        m_r = model.mass.tocsr()[keep][:, keep].tocsc()
        lam = spl.eigsh(k_r, k=min(lowest, n - 2), M=m_r, sigma=0.0, which="LM",
                        return_eigenvectors=False)
        return np.sort(np.sqrt(np.clip(lam, 0.0, None))) / (2 * math.pi)
    a = sps.bmat([[model.stiffness, sps.csr_matrix(b[:, None])],
                  [sps.csr_matrix(c[None, :]), None]]).tocsc()
    bb = sps.block_diag([model.mass, sps.csr_matrix((1, 1))]).tocsc()
    lam = spl.eigs(a, k=min(lowest, n - 2), M=bb, sigma=0.0, which="LM",
                   return_eigenvectors=False)
    lam = lam[(np.abs(lam.imag) <= 1e-6 * np.abs(lam)) & (lam.real > 0)].real
    return np.sort(np.sqrt(lam)) / (2 * math.pi)


def collocated_index(b: Array, c: Array, rtol: float = 1e-12) -> int | None:
    """The one coordinate both b and c act on, or None when they act elsewhere too."""
    ib, ic = int(np.argmax(np.abs(b))), int(np.argmax(np.abs(c)))
    if ib != ic or b[ib] == 0 or c[ic] == 0:
        return None
    rest_b = np.delete(np.abs(b), ib)
    rest_c = np.delete(np.abs(c), ic)
    small = (rest_b.size == 0 or rest_b.max() <= rtol * abs(b[ib])) and \
        (rest_c.size == 0 or rest_c.max() <= rtol * abs(c[ic]))
    return ib if small else None


def with_modal_damping(model: LinearModel, fmax_hz: float) -> LinearModel:
    """``model`` with its deferred modal damping built for a band up to ``fmax_hz``.

    Every mode below :data:`~cellact.dynamics.damping.MODAL_MARGIN` × ``fmax_hz`` is
    damped, at least the lowest 20 and at most
    :data:`~cellact.dynamics.damping.MODAL_MAX_MODES` (``docs/scaling.md``): closed-form
    modes for a uniform chain, shift-invert Lanczos otherwise. A model whose modal term is
    complete, or that has none, is returned as it is.
    """
    modal = model.modal_damping
    if modal is None or modal.complete:
        return model
    n = model.ndof
    limit = (2 * math.pi * MODAL_MARGIN * fmax_hz) ** 2
    floor, most = min(20, n - 1), min(MODAL_MAX_MODES, n - 1)
    if model.cell is not None:
        lam, _ = uniform_chain_eigenvalues(model)
        count = int(np.clip(np.count_nonzero(lam <= limit), floor, most))
        w2, z = natural_modes(model, count)
    else:  # Lanczos: the lowest 20, then all that may be needed at once
        w2, z = natural_modes(model, floor)
        if w2[-1] <= limit and most > floor:
            w2, z = natural_modes(model, most)
    keep = w2 <= limit
    keep[:floor] = True
    damped = ModalDamping.from_modes(modal.ratio, w2[keep], z[:, keep], model.mass,
                                     complete=False, mode_ratios=modal.mode_ratios)
    return dataclasses.replace(model, modal_damping=damped)


def modal_damping_note(model: LinearModel, fmax_hz: float) -> str | None:
    """What a partial modal term leaves undamped below the margin of ``fmax_hz``, if
    anything (for the command to show)."""
    modal = model.modal_damping
    if modal is None or modal.complete or not modal.count:
        return None
    top = float(modal.omega[-1])
    if top > 2 * math.pi * MODAL_MARGIN * fmax_hz:
        return None
    rest = ("damped only by the load's dampers" if np.any(model.sparse_damping.data != 0)
            else "undamped")
    return (f"modal damping acts on the lowest {modal.count} of {model.ndof} modes (up to "
            f"{top / (2 * math.pi):.4g} Hz); the modes above are {rest} (see "
            "docs/scaling.md)")


def _describe(shape_q: Array, stroke_gain: float, units: int) -> str:
    """Which masses move, in or out of phase, in words."""
    phi, y = shape_q[0::2], shape_q[1::2]
    stroke = stroke_gain * phi
    tops = np.cumsum(stroke)
    bases = tops - stroke
    link2 = bases + stroke / 2
    mass = link2 + y
    scale = max(np.max(np.abs(tops)), np.max(np.abs(mass)), 1e-300)
    small = 1e-6 * scale
    same = (np.abs(mass) > small) & (np.abs(link2) > small) & (np.sign(mass) == np.sign(link2))
    if np.all(same):
        phase = "suspended mass moves in phase with the rhombus"
    elif not np.any(same):
        phase = "suspended mass moves against the rhombus (opposing phase)"
    else:
        phase = "suspended masses partly in, partly against the rhombus"
    if units == 1:
        ratio = abs(mass[0]) / max(abs(tops[0]), small)
        return f"{phase}; mass/output amplitude {ratio:.3g}"
    signs = np.sign(stroke[np.abs(stroke) > small])
    nodes = int(np.count_nonzero(np.diff(signs)))
    where = ("unit strokes all in phase" if nodes == 0
             else f"{nodes} sign change(s) of unit stroke along the chain")
    return f"{phase}; {where}"


def analyze_modes(model: LinearModel, lowest: int | None = None, input: str = "voltage",
                  output: str = "output") -> ModesResult:
    """Natural frequencies, mode shapes, modal masses and zeros of ``output/input``."""
    w2, z = natural_modes(model, lowest)
    assert model.to_paper is not None
    shapes = model.to_paper @ z  # (2N, k)
    c = model.output_vector(output)
    loads = sorted((name for name in model.output_rows if name[5:].isdigit()
                    and name.startswith("load_")), key=lambda name: int(name[5:]))
    load_rows = np.array([model.output_rows[name] for name in loads]).reshape(len(loads),
                                                                           model.ndof)
    modes = []
    for k in range(len(w2)):
        desc = _describe(shapes[:, k], model.stroke_gain, model.units)
        out = float(c @ z[:, k])  # z is mass-normalised: zᵀ M z = 1
        moves = abs(out) > 1e-9 * model.stroke_gain * np.max(np.abs(shapes[0::2, k]))
        scale = out if moves else float(np.max(np.abs(shapes[0::2, k])))
        mass = model.energy_factor / out**2 if moves else math.inf
        modes.append(Mode(k + 1, math.sqrt(max(w2[k], 0.0)) / (2 * math.pi),
                          shapes[:, k] / scale, mass, desc, load_rows @ z[:, k] / scale))
    zeros = transmission_zeros(model, input, output, lowest)
    if model.cell is not None:
        method = "closed form for a uniform chain"
    elif lowest is None or len(w2) == model.ndof or model.ndof <= 64:
        method = "dense"
    else:
        method = "sparse shift-invert Lanczos"
    return ModesResult(
        formulation=model.formulation, convention=model.convention, units=model.units,
        total_modes=model.ndof, method=method,
        natural_frequencies_hz=np.sqrt(np.clip(w2, 0, None)) / (2 * math.pi),
        modes=tuple(modes), zeros_hz=zeros, zeros_of=f"{output}/{input}",
    )
