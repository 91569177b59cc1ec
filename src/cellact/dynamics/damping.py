r"""Damping of the linear models (the paper's model is undamped): a sparse part and a
low-rank modal term.

A :class:`~cellact.dynamics.linear.LinearModel` carries its damping in two parts
(``docs/dynamics.md``, "Damping"):

- a sparse C_s: the viscous dashpots, Rayleigh's αM + βK and the load's dampers;
- for ``modal`` damping, a :class:`ModalDamping`: mass-normalised undamped modes
  Φ_K (n × K) and their rates 2ζω_k, standing for
  :math:`C_m = M\Phi_K\,\mathrm{diag}(2\zeta\omega_k)\,\Phi_K^T M`, which is never formed
  for a long chain. Its product with a vector costs O(nK) (:meth:`ModalDamping.force`).

Up to :data:`MODAL_ALL_LIMIT` coordinates every mode is damped (a dense ``eigh`` at
linearisation, as cheap as the model). Past it the term is *deferred*: the linearisation
records ζ only, and each analysis builds the modes its band needs
(:func:`cellact.analysis.modes.with_modal_damping`): every mode up to
:data:`MODAL_MARGIN` times the highest frequency asked for, at most
:data:`MODAL_MAX_MODES` of them; the response of the undamped rest is still exact (the full
banded solve), and a uniform chain without a load needs no basis at all (its FRF is a
closed-form modal sum over all 2N modes, each damped).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sps
from numpy.typing import NDArray

from cellact.design.drive import Damping
from cellact.errors import ModelError

__all__ = ["ModalDamping", "damping_terms", "MODAL_ALL_LIMIT", "MODAL_MARGIN",
           "MODAL_MAX_MODES"]

Array = NDArray[np.float64]

#: Up to this many coordinates modal damping damps every mode (dense eigh, dense C).
MODAL_ALL_LIMIT = 600
#: Past MODAL_ALL_LIMIT, every mode below MODAL_MARGIN x the highest frequency is damped.
MODAL_MARGIN = 3.0
#: ... but at most this many (n x K memory): O(N) with a fixed constant.
MODAL_MAX_MODES = 40


@dataclass(frozen=True)
class ModalDamping:
    r"""The modal term :math:`C_m = U\,\mathrm{diag}(r)\,U^T`, U = MΦ_K, r_k = 2ζω_k.

    Attributes
    ----------
    ratio : float
        ζ of every damped mode above ``mode_ratios``.
    omega : ndarray, (K,)
        Undamped natural frequencies of the damped modes, rad/s, ascending.
    shapes : ndarray, (n, K)
        Their mass-normalised shapes Φ_K (Φᵀ M Φ = I).
    mass_shapes : ndarray, (n, K)
        U = M Φ_K.
    complete : bool
        True when the K modes are all n of the model (C_m is then the modal damping
        matrix exactly). A *deferred* term (K = 0, not complete) damps nothing until an
        analysis builds the modes it needs.
    mode_ratios : tuple of float
        ζ_k of the lowest modes, in order of frequency (``Damping.mode_ratios``).
    """

    ratio: float
    omega: Array
    shapes: Array
    mass_shapes: Array
    complete: bool
    mode_ratios: tuple[float, ...] = ()

    @classmethod
    def deferred(cls, ratio: float, n: int, mode_ratios: tuple[float, ...] = ()
                 ) -> ModalDamping:
        """ζ recorded, no modes built yet."""
        empty = np.zeros((n, 0))
        return cls(ratio, np.zeros(0), empty, empty, False, tuple(mode_ratios))

    @classmethod
    def from_modes(cls, ratio: float, w2: Array, shapes: Array, mass: sps.spmatrix,
                   complete: bool, mode_ratios: tuple[float, ...] = ()) -> ModalDamping:
        """From eigenvalues ω² (K,) and M-normalised shapes (n, K)."""
        omega = np.sqrt(np.clip(np.asarray(w2, float), 0.0, None))
        return cls(ratio, omega, shapes, np.asarray(mass @ shapes), complete,
                   tuple(mode_ratios))

    def ratios_for(self, omega: Array) -> Array:
        """ζ of modes of natural frequencies ``omega`` (any order): ``mode_ratios`` for the
        lowest, in order of frequency, ``ratio`` for the rest."""
        zeta = np.full(len(omega), self.ratio)
        lowest = np.argsort(omega, kind="stable")[:len(self.mode_ratios)]
        zeta[lowest] = np.asarray(self.mode_ratios[:len(lowest)])
        return zeta

    @property
    def rates(self) -> Array:
        """2ζ_kω_k, 1/s, (K,)."""
        return 2 * self.ratios_for(self.omega) * self.omega

    @property
    def count(self) -> int:
        """K, the number of damped modes."""
        return len(self.omega)

    def force(self, velocity: Array) -> Array:
        """C_m ż = U diag(r) Uᵀ ż, O(nK); ``velocity`` (n,) or (n, m)."""
        u = self.mass_shapes
        coeff = u.T @ velocity
        return u @ (self.rates.reshape((-1,) + (1,) * (coeff.ndim - 1)) * coeff)

    def dense(self) -> Array:
        """C_m as a dense (n, n) array: for small models only."""
        u = self.mass_shapes
        return (u * self.rates) @ u.T


def damping_terms(damping: Damping, mass: sps.spmatrix, stiffness: sps.spmatrix,
                  viscous: sps.spmatrix | None) -> tuple[sps.csr_matrix, ModalDamping | None]:
    r"""(C_s, modal term) for a damping model (``docs/dynamics.md``, "Damping").

    ``modal``: no sparse part; every mode damped with its ratio ζ_k up to
    :data:`MODAL_ALL_LIMIT` coordinates (dense ``eigh``), a deferred term past it.
    ``rayleigh``: :math:`C_s = \alpha M + \beta K`. ``viscous``: the dashpots' matrix, given
    by the formulation. ``none``: zero. The formulation adds its load's dampers to C_s.
    """
    n = mass.shape[0]
    zero = sps.csr_matrix((n, n))
    if damping.model == "none":
        return zero, None
    if damping.model == "rayleigh":
        return (damping.alpha * mass + damping.beta * stiffness).tocsr(), None
    if damping.model == "viscous":
        if viscous is None:
            raise ModelError("viscous damping is not defined for this formulation")
        return viscous.tocsr(), None
    if n > MODAL_ALL_LIMIT:
        return zero, ModalDamping.deferred(damping.ratio, n, damping.mode_ratios or ())
    w2, phi = sl.eigh(stiffness.toarray(), mass.toarray())
    return zero, ModalDamping.from_modes(damping.ratio, w2, phi, mass, complete=True,
                                         mode_ratios=damping.mode_ratios or ())
