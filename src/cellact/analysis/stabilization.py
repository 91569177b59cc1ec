r"""Poles of a measured FRF by LSCF, and the stabilization diagram that picks the modes.

The least-squares complex-frequency-domain estimator (LSCF; P. Guillaume, P. Verboven,
S. Vanlanduit, H. Van der Auweraer, B. Peeters, *A poly-reference implementation of the
least-squares complex frequency-domain estimator*, IMAC XXI, 2003; the single-reference
case of PolyMAX) fits a common-denominator model in the discrete-time frequency variable
:math:`\Omega_f = e^{j\omega_f T_s}`, :math:`T_s = \pi/\omega_{max}`,

.. math:: H(\omega_f) \approx \frac{\sum_{k=0}^{n} b_k \Omega_f^k}
                                   {\sum_{k=0}^{n} a_k \Omega_f^k},

by linear least squares on :math:`W_f (B(\Omega_f) - H_f A(\Omega_f))`. Eliminating the
numerator leaves the reduced normal equations :math:`M a = 0` with
:math:`M = T - S^T R^{-1} S`, :math:`R = \mathrm{Re}(X^H X)`, :math:`S = \mathrm{Re}(X^H Y)`,
:math:`T = \mathrm{Re}(Y^H Y)`, solved with :math:`a_n = 1`. A root :math:`z_r` of
:math:`A` is the pole :math:`\lambda_r = \ln(z_r)/T_s`. The weight is
:math:`W_f = 1/|H_f|`, so that every decade of a displacement FRF counts alike.

Mathematical poles move as the model order grows; physical ones stay. The diagram runs the
estimator for every order up to ``max_order`` and marks a pole *stable* when a pole of the
order below lies within ``frequency_tolerance`` in frequency and ``damping_tolerance`` in
damping ratio. A mode is a pole that is stable over at least ``persistence`` consecutive
orders, with a damping ratio between 0 and ``max_damping`` and a frequency inside the band
the record excites; noise peaks do not stay put across orders and are not modes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cellact.errors import ModelError
from cellact.measure.records import FRFRecord

__all__ = ["lscf_poles", "StabilizationDiagram", "stabilization_diagram"]

Array = NDArray[np.float64]


def lscf_poles(frequency_hz: Array, response: NDArray[np.complex128], order: int
               ) -> NDArray[np.complex128]:
    """The poles (rad/s, upper half-plane) of the order-``order`` LSCF model of an FRF."""
    if order < 2:
        raise ModelError(f"LSCF order {order}: expected at least 2")
    omega = 2 * math.pi * np.asarray(frequency_hz, dtype=float)
    h = np.asarray(response, dtype=complex)
    ts = math.pi / omega[-1]
    basis = np.exp(1j * omega[:, None] * ts * np.arange(order + 1)[None, :])
    w = 1.0 / np.maximum(np.abs(h), np.finfo(float).tiny)
    x = w[:, None] * basis
    y = -(w * h)[:, None] * basis
    r = (x.conj().T @ x).real
    s = (x.conj().T @ y).real
    t = (y.conj().T @ y).real
    m = t - s.T @ np.linalg.solve(r, s)
    a = np.append(-np.linalg.lstsq(m[:order, :order], m[:order, order], rcond=None)[0], 1.0)
    if not np.all(np.isfinite(a)):
        return np.array([], dtype=complex)
    z = np.roots(a[::-1]).astype(complex)  # real roots come back as floats
    z = z[np.isfinite(z) & (np.abs(z) > 0)]
    lam = np.log(z) / ts
    return lam[lam.imag > 0]


@dataclass(frozen=True)
class StabilizationDiagram:
    """Poles per model order, their stability, and the modes chosen from them.

    Attributes
    ----------
    orders : ndarray of int
    frequencies_hz, damping_ratios : list of ndarray
        Per order, each pole's natural frequency and damping ratio.
    stable : list of ndarray of bool
        Per order, whether each pole is stable in frequency and damping.
    modes_hz, modes_damping : ndarray
        The chosen modes, lowest first.
    band_hz : (float, float)
        The band the poles were accepted in.
    persistence : int
    """

    orders: NDArray[np.int64]
    frequencies_hz: list[Array]
    damping_ratios: list[Array]
    stable: list[NDArray[np.bool_]]
    modes_hz: Array
    modes_damping: Array
    band_hz: tuple[float, float]
    persistence: int


def stabilization_diagram(frf: FRFRecord, max_order: int = 32,
                          band_hz: tuple[float, float] | None = None,
                          frequency_tolerance: float = 0.01, damping_tolerance: float = 0.1,
                          max_damping: float = 0.3, persistence: int = 6
                          ) -> StabilizationDiagram:
    """Run LSCF for orders 2..``max_order`` (even) and pick the modes (module docstring).

    ``band_hz`` defaults to the record's band, less 5 % at each end where the estimate's
    edges sit.
    """
    if max_order < 4:
        raise ModelError(f"stabilization diagram: max order {max_order}; expected at least 4")
    f, h = frf.frequency_hz, frf.response
    if len(f) < 2 * max_order + 2:
        raise ModelError(f"stabilization diagram: {len(f)} frequencies are too few for order "
                         f"{max_order}; lower the order or estimate a finer FRF")
    lo, hi = band_hz if band_hz is not None else (f[0] * 1.05, f[-1] / 1.05)
    orders = np.arange(2, max_order + 1, 2)
    freqs: list[Array] = []
    zetas: list[Array] = []
    stable: list[NDArray[np.bool_]] = []
    for n in orders:
        lam = lscf_poles(f, h, int(n))
        fn = np.abs(lam) / (2 * math.pi)
        zn = -lam.real / np.abs(lam)
        keep = np.argsort(fn)
        fn, zn = fn[keep], zn[keep]
        ok = np.zeros(len(fn), dtype=bool)
        if freqs:
            pf, pz = freqs[-1], zetas[-1]
            for i, (fi, zi) in enumerate(zip(fn, zn, strict=True)):
                if len(pf) == 0:
                    break
                j = int(np.argmin(np.abs(pf - fi)))
                ok[i] = (abs(pf[j] - fi) <= frequency_tolerance * fi
                         and abs(pz[j] - zi) <= damping_tolerance * max(abs(zi), 1e-3))
        freqs.append(fn)
        zetas.append(zn)
        stable.append(ok)
    modes_hz, modes_zeta = _modes(freqs, zetas, stable, (lo, hi), frequency_tolerance,
                                  max_damping, persistence)
    return StabilizationDiagram(orders, freqs, zetas, stable, modes_hz, modes_zeta,
                                (float(lo), float(hi)), persistence)


def _modes(freqs: list[Array], zetas: list[Array], stable: list[NDArray[np.bool_]],
           band: tuple[float, float], tol: float, max_damping: float, persistence: int
           ) -> tuple[Array, Array]:
    """Follow each stable pole down the orders; keep the ones stable ``persistence`` orders
    in a row, physical and in band. Frequency and damping are the highest order's."""
    found: list[tuple[float, float]] = []
    for k in range(len(freqs) - 1, -1, -1):
        for fi, zi, ok in zip(freqs[k], zetas[k], stable[k], strict=True):
            if not ok or not band[0] <= fi <= band[1] or not 0 < zi <= max_damping:
                continue
            if any(abs(fi - g) <= 2 * tol * fi for g, _ in found):
                continue
            run, f_now = 0, fi
            for j in range(k, -1, -1):
                near = np.flatnonzero(np.abs(freqs[j] - f_now) <= tol * f_now)
                if near.size == 0 or not stable[j][near].any():
                    break
                run += 1
                f_now = float(freqs[j][near[0]])
            if run >= persistence:
                found.append((float(fi), float(zi)))
    found.sort()
    return (np.array([x for x, _ in found]), np.array([z for _, z in found]))
