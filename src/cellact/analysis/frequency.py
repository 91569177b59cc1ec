r"""Frequency response :math:`H(j\omega) = c\,(K - \omega^2 M + j\omega C)^{-1} b`.

Vectorised over frequencies and over designs (a leading batch axis): models of up to
:data:`BATCHED_LIMIT` coordinates are solved as one batched dense solve, shape
``(ndesigns, nfreqs, n, n)``. Larger ones (``docs/scaling.md``), without any n x n array:

- modal superposition over every mode when that is exact: a complete modal term, or the
  closed-form modes of a uniform chain (O(N) per frequency, all 2N modes damped);
- otherwise one banded LU solve per frequency (O(N) each), with the damped modes of a
  partial modal term added exactly (:func:`_banded`).

Markers come from the lowest 40 modes and zeros of a long model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps
from numpy.typing import NDArray
from scipy.linalg.lapack import zgbsv as _gbsv

from cellact.analysis.modes import (
    analyze_modes,
    modal_damping_note,
    uniform_chain_eigenvalues,
    uniform_chain_values,
    with_modal_damping,
)
from cellact.dynamics.linear import INPUTS, LinearModel
from cellact.errors import ModelError

__all__ = ["FrequencyResponse", "frequency_response", "response_unit", "log_grid",
           "interpolated_peak", "BATCHED_LIMIT"]

#: Models up to this many coordinates are solved as one batched dense solve.
BATCHED_LIMIT = 64
#: A sparse damping on at most this many coordinates is treated as low rank.
_LOW_RANK = 16
#: Frequencies x modes evaluated at once by the modal sum.
_CHUNK = 1 << 20


@dataclass(frozen=True)
class FrequencyResponse:
    """H over a frequency grid, for one or several models (batch axis first).

    Attributes
    ----------
    frequency_hz : ndarray, (nfreqs,)
    response : complex ndarray, (ndesigns, nfreqs)
    input, output, unit : str
    resonances_hz, antiresonances_hz : tuple of ndarray
        Per model, the natural frequencies and zeros inside the grid (of a long model,
        among its lowest 40).
    notes : tuple of str
        What the user should know about the approximation, e.g. modes that the modal
        damping of a long chain with a load leaves undamped (``docs/scaling.md``).
    """

    frequency_hz: NDArray[np.float64]
    response: NDArray[np.complex128]
    input: str
    output: str
    unit: str
    resonances_hz: tuple[NDArray[np.float64], ...]
    antiresonances_hz: tuple[NDArray[np.float64], ...]
    notes: tuple[str, ...] = ()

    @property
    def magnitude_db(self) -> NDArray[np.float64]:
        """20 log10 |H|, (ndesigns, nfreqs)."""
        with np.errstate(divide="ignore"):
            return 20 * np.log10(np.abs(self.response))

    @property
    def phase_deg(self) -> NDArray[np.float64]:
        """Unwrapped phase in degrees, (ndesigns, nfreqs)."""
        return np.degrees(np.unwrap(np.angle(self.response), axis=-1))


def log_grid(fmin: float, fmax: float, points: int) -> NDArray[np.float64]:
    """A logarithmic frequency grid, Hz."""
    if not (0 < fmin < fmax) or not math.isfinite(fmax):
        raise ModelError(f"frequency range {fmin:g} Hz to {fmax:g} Hz: expected "
                         "0 < fmin < fmax")
    if points < 2:
        raise ModelError(f"points = {points}: expected at least 2")
    return np.geomspace(fmin, fmax, points)


def interpolated_peak(frequency_hz: NDArray[np.float64], response: NDArray,
                      near_hz: float | None = None) -> tuple[float, float]:
    r"""(f, |H|) of a peak of a sampled response, between the samples.

    The peak is the largest sample, or with ``near_hz`` the local maximum of |H| nearest
    to it. Near a resonance of damping ζ, :math:`1/|H|^2 \propto \delta^2 + \zeta^2` with
    the detuning :math:`\delta \approx \ln(f/f_n)`: a parabola in log f. The parabola
    through that sample and its two neighbours gives the peak's frequency and height,
    within 1 % even when the step in log f is as large as ζ (where the largest sample can
    be 10 % below the peak), and to second order in the step as it shrinks.
    A peak on the grid's edge is the sample itself.

    Parameters
    ----------
    frequency_hz : ndarray, (nfreqs,)
        Increasing, positive.
    response : ndarray, (nfreqs,)
        H (complex) or |H|.
    near_hz : float, optional
        Pick the local maximum nearest to this frequency (e.g. a natural frequency).

    Returns
    -------
    (float, float)
        The peak's frequency (Hz) and |H| there.
    """
    f = np.asarray(frequency_hz, dtype=float)
    mag = np.abs(np.asarray(response))
    if f.shape != mag.shape or f.ndim != 1 or len(f) == 0:
        raise ModelError(f"a peak of {mag.shape} values over {f.shape} frequencies: expected "
                         "one value per frequency")
    good = np.isfinite(mag) & (mag > 0)
    if not np.any(good):
        raise ModelError("no peak: the response is zero or not finite everywhere")
    m = np.where(good, mag, 0.0)
    if near_hz is None:
        k = int(np.argmax(m))
    else:
        local = good.copy()
        if len(m) > 1:
            local[1:] &= m[1:] >= m[:-1]
            local[:-1] &= m[:-1] >= m[1:]
        candidates = np.flatnonzero(local)
        if not len(candidates):
            candidates = np.flatnonzero(good)
        k = int(candidates[np.argmin(np.abs(np.log(f[candidates] / near_hz)))])
    if k == 0 or k == len(f) - 1 or not np.all(good[k - 1:k + 2]):
        return float(f[k]), float(mag[k])
    x = np.log(f[k - 1:k + 2])
    y = 1.0 / m[k - 1:k + 2] ** 2
    # y = a (x - x1)² + b (x - x1) + y1 through the three points (steps may differ)
    h0, h1 = x[0] - x[1], x[2] - x[1]
    d0, d1 = y[0] - y[1], y[2] - y[1]
    a = (d1 * h0 - d0 * h1) / (h0 * h1 * (h1 - h0))
    b = (d0 * h1**2 - d1 * h0**2) / (h0 * h1 * (h1 - h0))
    dx = float(np.clip(-b / (2 * a), h0, h1)) if a > 0 else 0.0
    bottom = y[1] + b * dx + a * dx * dx
    if not 0 < bottom <= y[1]:
        return float(f[k]), float(mag[k])
    return float(f[k] * math.exp(dx)), float(bottom ** -0.5)


def response_unit(input: str, output: str) -> str:
    """The unit of H: output unit over input unit."""
    top = "rad" if output.startswith("phi") else "m"
    return f"{top}/{INPUTS.get(input, '?')}"


def _batched(models: Sequence[LinearModel], b: NDArray, c: NDArray,
             omega: NDArray[np.float64]) -> NDArray[np.complex128]:
    m = np.stack([x.mass.toarray() for x in models])          # (nd, n, n)
    k = np.stack([x.stiffness.toarray() for x in models])
    cd = np.stack([x.damping.toarray() for x in models])
    w = omega[None, :, None, None]
    z = k[:, None] - w**2 * m[:, None] + 1j * w * cd[:, None]  # (nd, nf, n, n)
    rhs = np.broadcast_to(b[:, None, :, None], z.shape[:-1] + (1,)).astype(complex)
    x = np.linalg.solve(z, rhs)[..., 0]                        # (nd, nf, n)
    return np.einsum("dn,dfn->df", c, x)


def _superposition(model: LinearModel, b: NDArray, c: NDArray,
                   omega: NDArray[np.float64]) -> NDArray[np.complex128] | None:
    r"""H by modal superposition over *every* mode, or None where that is not exact or cheap.

    .. math:: H = \sum_k \frac{(c\phi_k)(\phi_k^T b)}{\omega_k^2 - \omega^2
              + 2j\zeta\omega_k\omega}

    with all n modes: those of a complete modal term, or the closed-form modes of a
    uniform chain whose b and c touch a few coordinates (their values there cost O(N) for
    all 2N modes, :func:`~cellact.analysis.modes.uniform_chain_values`). Exact when the
    sparse damping is zero; a sparse damping of low rank (a load's dampers) is added by
    Woodbury's identity in modal coordinates; any other sparse damping returns None.
    """
    modal = model.modal_damping
    cs = model.sparse_damping.tocoo()
    live = cs.data != 0
    support = np.unique(np.concatenate((cs.row[live], cs.col[live])))
    if len(support) > _LOW_RANK:
        return None
    if modal is not None and modal.complete:
        lam, phi_c, phi_b = modal.omega**2, c @ modal.shapes, b @ modal.shapes
        rates = modal.rates
        phi_v = modal.shapes[support]                            # (r0, K)
    elif model.cell is not None:
        rows = np.flatnonzero((b != 0) | (c != 0))
        if len(rows) > _LOW_RANK:
            return None
        lam, kap = uniform_chain_eigenvalues(model)
        rows = np.union1d(rows, support)
        values = uniform_chain_values(model, lam, kap, rows)     # (rows, 2N)
        phi_c, phi_b = c[rows] @ values, b[rows] @ values
        phi_v = values[np.searchsorted(rows, support)]
        omega_k = np.sqrt(np.clip(lam, 0.0, None))
        rates = 0.0 * omega_k if modal is None else 2 * modal.ratios_for(omega_k) * omega_k
    else:
        return None
    w = omega[:, None]
    if not len(support):  # in chunks of frequencies: O(K) memory per frequency
        weight = phi_c * phi_b
        step = max(1, _CHUNK // len(lam))
        return np.concatenate([(1.0 / (lam - w[i:i + step]**2 + 1j * w[i:i + step] * rates))
                               @ weight for i in range(0, len(omega), step)])
    # C_s = V diag(s) Vᵀ of rank r on its few coordinates; K ≤ 600 modes here
    inv_d = 1.0 / (lam[None, :] - w**2 + 1j * w * rates[None, :])  # (nf, K)
    s_vals, s_vecs = np.linalg.eigh(_block(model.sparse_damping, support))
    keep = np.abs(s_vals) > 1e-12 * np.max(np.abs(s_vals))
    wv = phi_v.T @ s_vecs[:, keep]                               # ΦᵀV, (K, r)
    cap = np.einsum("kr,fk,ks->frs", wv, inv_d, wv)              # (nf, r, r)
    cap += np.eye(keep.sum()) / (1j * omega[:, None, None] * s_vals[keep][None, None, :])
    left = (inv_d * phi_c) @ wv                                  # (nf, r)
    right = (inv_d * phi_b) @ wv
    h = inv_d @ (phi_c * phi_b)
    return h - np.einsum("fr,fr->f", left, np.linalg.solve(cap, right[..., None])[..., 0])


def _block(matrix: sps.spmatrix, rows: NDArray) -> NDArray[np.float64]:
    """The dense block of a sparse matrix on ``rows`` x ``rows``."""
    return matrix.tocsr()[rows][:, rows].toarray()


def _banded(model: LinearModel, b: NDArray, c: NDArray,
            omega: NDArray[np.float64]) -> NDArray[np.complex128]:
    r"""H from one banded LU solve per frequency, O(N) each, plus the modal term.

    :math:`A = K - \omega^2 M + j\omega C_s` (half-bandwidth 3 for the chain and its
    load) is solved with LAPACK's banded LU, ``zgbsv``. The K damped modes of a partial
    modal term are added exactly: with no sparse damping,
    :math:`H = cA^{-1}b + \sum_k (c\phi_k)(\phi_k^Tb)[1/(\omega_k^2 - \omega^2 +
    2j\zeta\omega_k\omega) - 1/(\omega_k^2 - \omega^2)]` (one solve); otherwise by
    Woodbury's identity with U = MΦ_K (K + 1 right-hand sides).
    """
    modal = model.modal_damping
    mats = [sps.coo_matrix(x) for x in (model.stiffness, model.mass, model.sparse_damping)]
    u = max(int(np.max(np.abs(x.row - x.col))) if x.nnz else 0 for x in mats)
    n = model.ndof
    bands = np.zeros((3, 2 * u + 1, n))
    for band, x in zip(bands, mats, strict=True):
        np.add.at(band, (u + x.row - x.col, x.col), x.data)
    count = 0 if modal is None else modal.count
    has_cs = bool(np.any(mats[2].data != 0))
    if count == 0 or not has_cs:
        rhs = b.astype(complex)
    else:
        assert modal is not None  # count > 0: there is a modal term
        rhs = np.column_stack((b, modal.mass_shapes)).astype(complex)
    out = np.empty(len(omega), dtype=complex)
    ab = np.zeros((3 * u + 1, n), dtype=complex)  # LAPACK's gbsv storage: u rows for fill
    for i, w in enumerate(omega):
        np.multiply(bands[0], 1.0, out=ab[u:])
        ab[u:] -= w**2 * bands[1]
        if has_cs:
            ab[u:] += (1j * w) * bands[2]
        _, _, x, info = _gbsv(u, u, ab, rhs, overwrite_ab=1, overwrite_b=0)
        if info:
            raise ModelError(f"K - ω²M + jωC is singular at {w / (2 * math.pi):.6g} Hz: an "
                             "undamped resonance on the grid")
        if count == 0:
            out[i] = c @ x
        elif not has_cs:
            assert modal is not None  # count > 0
            lam, r = modal.omega**2, modal.rates
            weight = (c @ modal.shapes) * (b @ modal.shapes)
            out[i] = c @ x + weight @ (1 / (lam - w**2 + 1j * w * r) - 1 / (lam - w**2))
        else:
            assert modal is not None  # count > 0
            xb, xu = x[:, 0], x[:, 1:]
            cap = np.diag(1 / (1j * w * modal.rates)) + modal.mass_shapes.T @ xu
            out[i] = c @ xb - (c @ xu) @ np.linalg.solve(cap, modal.mass_shapes.T @ xb)
    return out


def _response(model: LinearModel, b: NDArray, c: NDArray, omega: NDArray[np.float64],
              notes: list[str]) -> NDArray[np.complex128]:
    """H of one model too large for the batched dense solve (see the module docstring)."""
    h = _superposition(model, b, c, omega)
    if h is not None:
        return h
    fmax = float(np.max(omega)) / (2 * math.pi)
    model = with_modal_damping(model, fmax)
    note = modal_damping_note(model, fmax)
    if note:
        notes.append(note)
    return _banded(model, b, c, omega)


def frequency_response(models: LinearModel | Sequence[LinearModel],
                       frequency_hz: NDArray[np.float64], input: str = "voltage",
                       output: str = "output", markers: bool = True) -> FrequencyResponse:
    """Frequency response of ``output/input`` for one model or a batch of them.

    A single model is the batch of one: ``response`` has shape ``(1, nfreqs)``.
    """
    batch = [models] if isinstance(models, LinearModel) else list(models)
    freqs = np.asarray(frequency_hz, dtype=float)
    omega = 2 * math.pi * freqs
    b = np.stack([x.input_vector(input) for x in batch])
    c = np.stack([x.output_vector(output) for x in batch])
    sizes = {x.ndof for x in batch}
    notes: list[str] = []
    if len(sizes) == 1 and sizes.pop() <= BATCHED_LIMIT:
        h = _batched(batch, b, c, omega)
    else:
        h = np.stack([_response(x, bi, ci, omega, notes)
                      for x, bi, ci in zip(batch, b, c, strict=True)])
    res, anti = [], []
    for x in batch:
        if markers:
            lowest = None if x.ndof <= 400 else 40
            modes = analyze_modes(x, lowest=lowest, input=input, output=output)
            inside = lambda f: f[(f >= freqs[0]) & (f <= freqs[-1])]  # noqa: E731
            res.append(inside(modes.natural_frequencies_hz))
            anti.append(inside(modes.zeros_hz))
        else:
            res.append(np.array([]))
            anti.append(np.array([]))
    return FrequencyResponse(freqs, h, input, output, response_unit(input, output),
                             tuple(res), tuple(anti), tuple(dict.fromkeys(notes)))
