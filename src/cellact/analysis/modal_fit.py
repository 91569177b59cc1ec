"""A modal fit of a measured FRF, independent of the physical model.

A rational function H(s) ≈ N(s)/D(s) in the normalised variable s/ω₀ (ω₀ the band's
geometric centre) is fitted by Sanathanan-Koerner iteration: each step solves the linear
least-squares problem N(s) - H D(s) = 0 weighted by 1/|D_prev(s)|, which converges to the
nonlinear fit of N/D. D has degree 2 × (number of resonances), N two less (a displacement
over a force or voltage falls as 1/ω² above the modes). Poles give natural frequencies and
damping ratios; the roots of N give the zeros.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cellact.errors import ModelError
from cellact.measure.records import FRFRecord

__all__ = ["ModalFit", "modal_fit"]


@dataclass(frozen=True)
class ModalFit:
    """Natural frequencies (Hz) and damping ratios of the fitted poles, zeros (Hz)."""

    natural_frequencies_hz: NDArray[np.float64]
    damping_ratios: NDArray[np.float64]
    zeros_hz: NDArray[np.float64]
    response: NDArray[np.complex128]
    relative_error: float


def modal_fit(frf: FRFRecord, modes: int, weights: NDArray[np.float64] | None = None,
              iterations: int = 20) -> ModalFit:
    """Fit ``modes`` resonances to the FRF (weights: per frequency, default 1)."""
    if modes < 1:
        raise ModelError(f"modal fit: {modes} modes; expected at least one")
    f, h = frf.frequency_hz, frf.response
    na, nb = 2 * modes, 2 * modes - 2
    if len(f) < 2 * (na + nb + 1):
        raise ModelError("modal fit: too few frequencies for that many modes")
    w0 = 2 * math.pi * math.sqrt(f[0] * f[-1])
    s = 2j * math.pi * f / w0
    w = np.ones_like(f) if weights is None else np.asarray(weights, dtype=float)
    vn = np.vander(s, nb + 1, increasing=True)              # N = Σ b_k s^k
    vd = np.vander(s, na + 1, increasing=True)[:, 1:]       # D = 1 + Σ a_k s^k, k >= 1
    d_prev = np.ones_like(s)
    coef = None
    for _ in range(iterations):
        scale = w / np.abs(d_prev)
        a = np.hstack([vn, -h[:, None] * vd]) * scale[:, None]
        rhs = h * scale
        big = np.vstack([a.real, a.imag])
        coef, *_ = np.linalg.lstsq(big, np.concatenate([rhs.real, rhs.imag]), rcond=None)
        d_new = 1 + vd @ coef[nb + 1:]
        if np.max(np.abs(d_new - d_prev)) < 1e-12 * np.max(np.abs(d_new)):
            d_prev = d_new
            break
        d_prev = d_new
    assert coef is not None
    b, a_coef = coef[:nb + 1], np.concatenate(([1.0], coef[nb + 1:]))
    poles = np.roots(a_coef[::-1]) * w0
    zeros = np.roots(b[::-1]) * w0 if nb > 0 else np.array([])
    upper = poles[poles.imag > 0]
    order = np.argsort(np.abs(upper))
    upper = upper[order]
    fitted = (vn @ b) / (1 + vd @ coef[nb + 1:])
    err = float(np.sqrt(np.sum(w * np.abs(fitted - h) ** 2) / np.sum(w * np.abs(h) ** 2)))
    zu = zeros[zeros.imag > 0] if len(zeros) else zeros
    return ModalFit(
        natural_frequencies_hz=np.abs(upper) / (2 * math.pi),
        damping_ratios=-upper.real / np.abs(upper),
        zeros_hz=np.sort(np.abs(zu)) / (2 * math.pi),
        response=fitted, relative_error=err,
    )
