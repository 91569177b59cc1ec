r"""Roots of many bracketed scalar equations at once (Chandrupatla's method, vectorised).

Statics solves one equilibrium per rhombus per design; a sweep solves millions. Each
equation :math:`f_i(x) = 0` comes with a bracket :math:`[a_i, b_i]` on which :math:`f_i`
changes sign. Chandrupatla's method (T. R. Chandrupatla, *Advances in Engineering
Software* 28 (1997) 145-149) takes inverse quadratic steps when the last three points
allow it and bisects otherwise, so that, like Brent's method, it never leaves the bracket
and converges superlinearly; every equation advances in the same NumPy operations, and
each stops on its own tolerance.

SciPy has the same algorithm (``scipy.optimize.elementwise.find_root``); it is written
here, in thirty lines, because importing ``scipy.optimize`` costs 0.55 s, more than the
whole start-up budget of ``cellact validate`` (which runs the statics).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["bracketed_root"]

Array = NDArray[np.float64]


def bracketed_root(f: Callable[[Array, NDArray[np.intp]], Array], a: Array, b: Array,
                   xtol: float = 1e-15, rtol: float = 4 * np.finfo(float).eps,
                   maxiter: int = 100) -> Array:
    """Roots of ``f`` inside the brackets ``[a, b]``, elementwise.

    Parameters
    ----------
    f : callable
        ``f(x, index)``: the residuals at ``x`` of the equations numbered ``index`` (an
        integer array into the batch), so that only unconverged equations are evaluated.
    a, b : ndarray, (n,)
        Brackets, with ``f(a) * f(b) <= 0``.
    xtol, rtol : float
        Absolute and relative tolerance on the root (those of ``scipy.optimize.brentq``).
    maxiter : int
        Iterations before giving up; the best point so far is returned.

    Returns
    -------
    ndarray, (n,)
        Each root to within ``xtol + rtol |x|``.
    """
    a = np.array(a, dtype=float)  # x1 of the paper: the newest point
    b = np.array(b, dtype=float)  # x2: the other end of the bracket
    index = np.arange(a.size)     # which equations the working arrays hold
    fa, fb = f(a, index), f(b, index)
    root = np.where(np.abs(fa) < np.abs(fb), a, b)
    keep = (fa != 0) & (fb != 0)
    a, b, fa, fb, index = a[keep], b[keep], fa[keep], fb[keep], index[keep]
    t = np.full(a.size, 0.5)
    for _ in range(maxiter):
        if index.size == 0:
            break
        xt = a + t * (b - a)
        ft = f(xt, index)
        same = (ft < 0) == (fa < 0)
        # same sign as a: c <- a; otherwise c <- b and b <- a; then a <- xt
        c, fc = np.where(same, a, b), np.where(same, fa, fb)
        b, fb = np.where(same, b, a), np.where(same, fb, fa)
        a, fa = xt, ft
        best = np.abs(fa) < np.abs(fb)
        xm = np.where(best, a, b)
        dx = np.abs(b - a)
        tol = rtol * np.abs(xm) + xtol
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = (a - b) / (c - b)
            ph = (fa - fb) / (fc - fb)
            quadratic = (fa / (fa - fb) * fc / (fc - fb)
                         - (c - a) / (b - a) * fa / (fc - fa) * fb / (fb - fc))
            usable = (1 - np.sqrt(1 - xi) < ph) & (ph < np.sqrt(xi))
            tl = 0.5 * tol / dx
        t = np.clip(np.where(usable, quadratic, 0.5), tl, 1 - tl)
        root[index] = xm
        done = (dx < tol) | (fa == 0) | (fb == 0) | ((fa < 0) == (fb < 0)) | ~np.isfinite(xm)
        if done.any():
            going = ~done
            a, b, fa, fb, t, index = a[going], b[going], fa[going], fb[going], t[going], \
                index[going]
    return root
