"""Damping matrices for the linear models (the paper's model is undamped)."""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sps

from cellact.design.drive import Damping
from cellact.errors import ModelError

__all__ = ["damping_matrix", "MODAL_DENSE_LIMIT"]

#: Largest model (coordinates) for which modal damping builds its dense C.
MODAL_DENSE_LIMIT = 4000


def damping_matrix(damping: Damping, mass: sps.spmatrix, stiffness: sps.spmatrix,
                   viscous: sps.spmatrix | None) -> sps.spmatrix:
    r"""C for a damping model.

    ``modal``: :math:`C = M\Phi\,\mathrm{diag}(2\zeta\omega_k)\Phi^T M` with mass-normalised
    undamped modes, so that every mode has the ratio ζ (dense; up to
    :data:`MODAL_DENSE_LIMIT` coordinates). ``rayleigh``: :math:`C = \alpha M + \beta K`.
    ``viscous``: the dashpots' matrix, given by the formulation. ``none``: zero.
    """
    n = mass.shape[0]
    if damping.model == "none":
        return sps.csr_matrix((n, n))
    if damping.model == "rayleigh":
        return (damping.alpha * mass + damping.beta * stiffness).tocsr()
    if damping.model == "viscous":
        if viscous is None:
            raise ModelError("viscous damping is not defined for this formulation")
        return viscous.tocsr()
    if n > MODAL_DENSE_LIMIT:
        raise ModelError(f"modal damping needs all {n} modes, more than the {MODAL_DENSE_LIMIT} "
                         "it builds densely; use damping.model = 'rayleigh' or 'viscous' for "
                         "long chains")
    m = mass.toarray()
    w2, phi = sl.eigh(stiffness.toarray(), m)
    omega = np.sqrt(np.clip(w2, 0.0, None))
    mphi = m @ phi
    return sps.csr_matrix(mphi @ np.diag(2 * damping.ratio * omega) @ mphi.T)
