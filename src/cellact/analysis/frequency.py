r"""Frequency response :math:`H(j\omega) = c\,(K - \omega^2 M + j\omega C)^{-1} b`.

Vectorised over frequencies and over designs (a leading batch axis): small models are
solved as one batched dense solve, shape ``(ndesigns, nfreqs, n, n)``; large ones one
sparse factorisation per frequency (O(N) each for the banded chain).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spl
from numpy.typing import NDArray

from cellact.analysis.modes import analyze_modes
from cellact.dynamics.linear import INPUTS, LinearModel
from cellact.errors import ModelError

__all__ = ["FrequencyResponse", "frequency_response", "response_unit", "log_grid",
           "BATCHED_LIMIT"]

#: Models up to this many coordinates are solved as one batched dense solve.
BATCHED_LIMIT = 64


@dataclass(frozen=True)
class FrequencyResponse:
    """H over a frequency grid, for one or several models (batch axis first).

    Attributes
    ----------
    frequency_hz : ndarray, (nfreqs,)
    response : complex ndarray, (ndesigns, nfreqs)
    input, output, unit : str
    resonances_hz, antiresonances_hz : tuple of ndarray
        Per model, the natural frequencies and zeros inside the grid.
    """

    frequency_hz: NDArray[np.float64]
    response: NDArray[np.complex128]
    input: str
    output: str
    unit: str
    resonances_hz: tuple[NDArray[np.float64], ...]
    antiresonances_hz: tuple[NDArray[np.float64], ...]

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


def _sparse(model: LinearModel, b: NDArray, c: NDArray,
            omega: NDArray[np.float64]) -> NDArray[np.complex128]:
    m, k, cd = (x.tocsc().astype(complex) for x in (model.mass, model.stiffness, model.damping))
    out = np.empty(len(omega), dtype=complex)
    for i, w in enumerate(omega):
        out[i] = c @ spl.splu(sps.csc_matrix(k - w**2 * m + 1j * w * cd)).solve(
            b.astype(complex))
    return out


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
    if len(sizes) == 1 and sizes.pop() <= BATCHED_LIMIT:
        h = _batched(batch, b, c, omega)
    else:
        h = np.stack([_sparse(x, bi, ci, omega) for x, bi, ci in zip(batch, b, c, strict=True)])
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
                             tuple(res), tuple(anti))
