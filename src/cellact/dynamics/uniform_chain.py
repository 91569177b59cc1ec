r"""Natural frequencies of a chain of identical units in closed form, over a batch of designs.

Condensing each unit's y_p out of its dynamic stiffness :math:`D = K - \lambda M`
(u = Y_i, Y_{i+1}, y_pi; the unit is symmetric under Y_i ↔ Y_{i+1}) leaves
:math:`d = D_{00} - D_{02}^2/D_{22}` on the diagonal and
:math:`\beta = D_{01} - D_{02}D_{12}/D_{22}` between neighbouring junctions:
the junction equations :math:`\beta Y_{j-1} + 2d\,Y_j + \beta Y_{j+1} = 0` are
solved by :math:`Y_j = \sin((j-1)\kappa)` with :math:`\cos\kappa = -d/\beta`, which
meets the grounded base (Y_1 = 0). For each κ, :math:`D_{22}(d + \beta\cos\kappa) = 0` is
a quadratic in :math:`\lambda = \omega^2` whose two roots are one mode in each band
(:func:`band_eigenvalues`). The top's condition picks the κ:

free top (the actuator)
    :math:`\beta Y_N + d\,Y_{N+1} = 0` reduces to :math:`\cos N\kappa = 0`:
    :math:`\kappa_k = (2k-1)\pi/(2N)`, k = 1..N, 2N modes;
clamped top (the zeros of the top's response to the sources, which act there)
    :math:`Y_{N+1} = 0`: :math:`\sin N\kappa = 0`, :math:`\kappa_k = k\pi/N`, k = 1..N-1, and
    the mode of the suspended masses alone, :math:`D_{22} = 0`; 2N - 1 in all.

Each band is monotone in κ, so the lowest K modes are among the K smallest and the K
largest κ of each band: the lowest modes of any N cost O(K) per design.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cellact.dynamics.parameters import UnitCell

__all__ = ["band_eigenvalues", "chain_eigenvalues"]

Array = NDArray[np.float64]


def band_eigenvalues(cell: UnitCell | tuple[Array, Array], kappa: ArrayLike) -> Array:
    r"""Both roots λ of :math:`D_{22}(d + \beta\cos\kappa) = 0`, lower band first.

    With the unit's structure (:class:`~cellact.dynamics.parameters.UnitCell`:
    :math:`M_{00} = j`, :math:`M_{01} = M/2 - j`, :math:`M_{02} = M_{12} = m_p/2`,
    :math:`M_{22} = m_p`, :math:`K_{00} = -K_{01} = k`, :math:`K_{22} = 2k_y`) the quadratic
    :math:`a\lambda^2 + b\lambda + c = 0` has

    .. math:: a = A_0 + A_1\cos\kappa,\quad b = B_0 + B_1\cos\kappa,\quad
              c = k\,2k_y(1 - \cos\kappa),

    :math:`A_0 = j m_p - m_p^2/4`, :math:`A_1 = M_{01} m_p - m_p^2/4`,
    :math:`B_0 = -(k m_p + 2k_y j)`, :math:`B_1 = k m_p - 2k_y M_{01}`; its roots are
    :math:`c/q` and :math:`q/a` with :math:`q = -(b - \sqrt{b^2 - 4ac})/2` (a > 0 > b, c ≥ 0
    for positive definite M and K), the lower first.

    Parameters
    ----------
    cell : UnitCell or (ndarray, ndarray)
        One unit's mass and stiffness in u = (Y_i, Y_{i+1}, y_pi), batch shape (...).
    kappa : array_like, broadcastable to (..., K)
        The wavenumbers κ. :math:`1 - \cos\kappa` is computed as :math:`2\sin^2(\kappa/2)`:
        the lowest modes of a long chain have κ ~ 1/N, where 1 - cos κ would lose every
        digit.

    Returns
    -------
    ndarray, (..., K, 2)
    """
    if not isinstance(cell, UnitCell):
        cell = UnitCell.from_dense(*cell)
    j, m01, hp, mp, k, ky2 = (np.asarray(v)[..., None] for v in (
        cell.j, cell.half_mass - cell.j, cell.half_suspended, cell.suspended, cell.k,
        cell.k_suspension))
    c = np.cos(kappa)
    one_minus_c = 2 * np.sin(np.asarray(kappa) / 2) ** 2
    a = (j * mp - hp * hp) + c * (m01 * mp - hp * hp)
    b = -(k * mp + ky2 * j) + c * (k * mp - ky2 * m01)
    c0 = (k * ky2) * one_minus_c
    q = 0.5 * (np.sqrt(b * b - 4 * a * c0) - b)
    return np.stack((c0 / q, q / a), axis=-1)


def _kappas(units: int, lowest: int | None, top: str) -> Array:
    """The κ the lowest modes can have, for one chain length: all of them, or the
    ``lowest`` smallest and largest of each band (each band is monotone in κ)."""
    count = units if top == "free" else units - 1
    index = np.arange(1, count + 1)
    if lowest is not None and count > 2 * lowest:
        index = np.concatenate((index[:lowest], index[-lowest:]))
    return (2 * index - 1) * math.pi / (2 * units) if top == "free" else index * math.pi / units


def chain_eigenvalues(cell: UnitCell | tuple[Array, Array], units: ArrayLike,
                      lowest: int | None = None, top: str = "free") -> tuple[Array, Array]:
    """The eigenvalues λ = ω² of a uniform chain, ascending, and the κ of each.

    Parameters
    ----------
    cell : UnitCell or (ndarray, ndarray)
        One unit's mass and stiffness (:func:`cellact.dynamics.parameters.unit_cell`), batch
        shape (...).
    units : int or ndarray
        N: one number, or one per design (shape (...)).
    lowest : int, optional
        Only the lowest K (NaN where the chain has fewer modes); all of them when not
        given (``units`` must then be one number).
    top : ``"free"`` or ``"clamped"``
        The chain itself, or the chain with its top held (see the module docstring).

    Returns
    -------
    lam, kappa : ndarray, (..., K)
        κ is π for the clamped chain's suspended-mass mode.
    """
    if top not in ("free", "clamped"):
        raise ValueError(f"top = {top!r}: expected 'free' or 'clamped'")
    n = np.asarray(units)
    if n.ndim == 0:
        kappa = _kappas(int(n), lowest, top)                       # (C,)
        with np.errstate(invalid="ignore", divide="ignore"):
            lam = band_eigenvalues(cell, kappa)                    # (..., C, 2)
        kap = np.broadcast_to(np.repeat(kappa, 2), lam.shape[:-2] + (2 * kappa.size,))
        lam = lam.reshape(lam.shape[:-2] + (-1,))
    else:
        if lowest is None:
            raise ValueError("all the modes of chains of different lengths: give lowest")
        count = (n if top == "free" else n - 1)[..., None]
        j = np.arange(1, lowest + 1)
        high = count + 1 - j                  # the largest κ, not already among the smallest
        index = np.concatenate((np.broadcast_to(j, high.shape), high), axis=-1)
        valid = np.concatenate((j <= count, (high > lowest) & (high >= 1)), axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            kappa = ((2 * index - 1) * math.pi / (2 * n[..., None]) if top == "free"
                     else index * math.pi / n[..., None])
            lam = band_eigenvalues(cell, kappa)
        lam = np.where(valid[..., None], lam, np.inf).reshape(lam.shape[:-2] + (-1,))
        kap = np.repeat(np.where(valid, kappa, np.nan), 2, axis=-1)
    if top == "clamped":
        unit = cell if isinstance(cell, UnitCell) else UnitCell.from_dense(*cell)
        alone = np.broadcast_to(np.asarray(unit.k_suspension / unit.suspended),
                                lam.shape[:-1])[..., None]
        lam = np.concatenate((lam, alone), axis=-1)
        kap = np.concatenate((np.broadcast_to(kap, lam.shape[:-1] + (kap.shape[-1],)),
                              np.full(alone.shape, math.pi)), axis=-1)
    # one κ of a free chain (its two bands) or none of a clamped one: already in order
    if lam.shape[-1] > 2 or (top == "clamped" and lam.shape[-1] > 1):
        order = np.argsort(lam, axis=-1, kind="stable")
        lam = np.take_along_axis(lam, order, axis=-1)
        kap = np.take_along_axis(np.broadcast_to(kap, lam.shape), order, axis=-1)
    if lowest is not None and lam.shape[-1] != lowest:
        pad = max(0, lowest - lam.shape[-1])
        widths = [(0, 0)] * (lam.ndim - 1) + [(0, pad)]
        lam = np.pad(lam[..., :lowest], widths, constant_values=np.nan)
        kap = np.pad(np.broadcast_to(kap, lam.shape[:-1] + (kap.shape[-1],))[..., :lowest],
                     widths, constant_values=np.nan)
    if n.ndim:
        lam = np.where(np.isinf(lam), np.nan, lam)
    return lam, kap
