r"""The stack's hysteresis and creep: the Prandtl–Ishlinskii (PI) operator on sampled
signals, its exact inverse, and a logarithmic creep operator (``docs/hysteresis.md``).

The play (backlash) operator of threshold r ≥ 0 maps an input v to (eq. H1)

.. math:: z_k = F_r[v]_k = \min\bigl(\max(z_{k-1},\, v_k - r),\, v_k + r\bigr),

and the PI operator is the weighted sum y = Σ_i w_i F_{r_i}[v] (eq. H2). Initial state
convention (eq. H3): before the first sample every operator is at rest at zero (the
demagnetised stack), so that z_0 = clip(0, v_0 − r, v_0 + r): the state reached by a
monotone input from 0 to v_0, the initial loading curve. Any other state may be given.

The exact inverse of a PI operator with w_0 > 0 and positive partial sums is a PI operator
(Krejčí & Kuhnen 2001; Kuhnen 2003) with thresholds and weights (eqs. H5, H6)

.. math::
    r'_i = \sum_{j\le i} w_j (r_i - r_j), \qquad w'_0 = 1/w_0, \qquad
    w'_i = -\frac{w_i}{S_i S_{i-1}}, \quad S_i = \sum_{j \le i} w_j,

and its state matching a forward state z is z'_i = S_i z_i + Σ_{j>i} w_j z_j (eq. H7).

The creep term (eq. H9) is a causal linear operator on the PI output: a sum of first-order
modes of log-spaced time constants whose step response is γ Y log10(1 + t/t_0) (eq. H8),
the logarithmic creep law, up to a horizon.

The play recursion is evaluated without a loop over time: clamps compose into clamps,
clip(clip(z, a, b), c, d) = clip(z, clip(a, c, d), clip(b, c, d)), so the prefix
compositions are a scan done by doubling, log2(n) vectorised passes, and the result is the
sequential recursion's bit for bit (only min and max are taken).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import lfilter

from cellact.design.hysteresis import StackHysteresis
from cellact.design.stack import PZTStack
from cellact.errors import ModelError

__all__ = ["PIOperator", "play", "inverse_parameters", "loop_area", "symmetric_loop_area",
           "one_sided_loop_area", "loop_energy", "loop_width", "CreepOperator", "StackTransducer",
           "stack_transducer", "CHUNK"]

Array = NDArray[np.float64]

#: Samples per pass of the doubling scan (bounds its memory to a few (CHUNK, n) arrays).
CHUNK = 1 << 15


def _clamp_scan(lo: Array, hi: Array) -> tuple[Array, Array]:
    """Prefix compositions of the clamps clip(·, lo_k, hi_k), (n, m) each, by doubling.

    After the pass with shift d, row k holds the composition of the clamps of samples
    max(0, k − 2d + 1)..k; after ⌈log2 n⌉ passes, of samples 0..k.
    """
    n = lo.shape[0]
    d = 1
    while d < n:
        lo_new, hi_new = lo.copy(), hi.copy()
        # later (k) after earlier (k - d): clip(z, clip(lo_e, lo_l, hi_l), clip(hi_e, ...))
        lo_new[d:] = np.minimum(np.maximum(lo[:-d], lo[d:]), hi[d:])
        hi_new[d:] = np.minimum(np.maximum(hi[:-d], lo[d:]), hi[d:])
        lo, hi = lo_new, hi_new
        d *= 2
    return lo, hi


def play(v: ArrayLike, thresholds: ArrayLike, state: ArrayLike | None = None) -> Array:
    """Outputs of play operators of the given thresholds driven by ``v`` (eq. H1).

    Parameters
    ----------
    v : array_like, (n,)
        The input samples.
    thresholds : array_like, (m,)
        r_i ≥ 0.
    state : array_like, (m,), optional
        The operators' outputs before the first sample (default: zero, eq. H3).

    Returns
    -------
    ndarray, (n, m)
        z_k,i = F_{r_i}[v]_k, equal bit for bit to the sequential recursion.
    """
    x = np.asarray(v, dtype=float).ravel()
    r = np.asarray(thresholds, dtype=float).ravel()
    z = np.zeros(r.shape) if state is None else np.asarray(state, dtype=float).ravel()
    if z.shape != r.shape:
        raise ModelError(f"play state has shape {z.shape}; expected ({len(r)},)")
    out = np.empty((len(x), len(r)))
    for start in range(0, len(x), CHUNK):
        seg = x[start:start + CHUNK, None]                               # (c, 1)
        lo, hi = _clamp_scan(seg - r, seg + r)                            # (c, m)
        out[start:start + len(seg)] = np.minimum(np.maximum(z, lo), hi)
        z = out[start + len(seg) - 1]
    return out


def inverse_parameters(thresholds: ArrayLike, weights: ArrayLike) -> tuple[Array, Array]:
    """Thresholds and weights of the exact inverse PI operator (eqs. H5, H6).

    On a monotone branch the forward operator's slope after an input change Δv from the
    last reversal, 2r_i < Δv < 2r_{i+1}, is S_i = w_0 + ... + w_i, and its output change at
    Δv = 2r_i is 2r'_i; the inverse has slope 1/S_i there, whence w'_i = 1/S_i − 1/S_{i−1}.
    Krejčí & Kuhnen (2001), Kuhnen (2003).
    """
    r = np.asarray(thresholds, dtype=float)
    w = np.asarray(weights, dtype=float)
    _check(r, w)
    s = np.cumsum(w)                                                   # S_i
    r_inv = np.array([float(np.sum(w[:i + 1] * (r[i] - r[:i + 1]))) for i in range(len(r))])
    w_inv = np.empty_like(w)
    w_inv[0] = 1.0 / w[0]
    w_inv[1:] = -w[1:] / (s[1:] * s[:-1])
    return r_inv, w_inv


def _check(r: Array, w: Array) -> None:
    if r.ndim != 1 or r.shape != w.shape or not len(r):
        raise ModelError(f"thresholds {r.shape} and weights {w.shape}: expected two "
                         "non-empty vectors of one length")
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(w))):
        raise ModelError("thresholds and weights: expected finite values")
    if r[0] != 0 or np.any(np.diff(r) <= 0):
        raise ModelError(f"thresholds {r.tolist()}: expected 0 first, then increasing")


@dataclass(frozen=True)
class PIOperator:
    """A Prandtl–Ishlinskii operator y = Σ w_i F_{r_i}[v] (eq. H2).

    Attributes
    ----------
    thresholds, weights : ndarray, (m,)
        r_i (0 first, increasing; units of the input) and w_i (output per input).
    """

    thresholds: Array
    weights: Array

    def __post_init__(self) -> None:
        r = np.asarray(self.thresholds, dtype=float)
        w = np.asarray(self.weights, dtype=float)
        _check(r, w)
        object.__setattr__(self, "thresholds", r)
        object.__setattr__(self, "weights", w)

    @classmethod
    def from_hysteresis(cls, hysteresis: StackHysteresis) -> PIOperator:
        """The operator of a :class:`cellact.design.hysteresis.StackHysteresis` (V → m)."""
        return cls(np.array(hysteresis.thresholds, dtype=np.float64),
                   np.array(hysteresis.weights, dtype=np.float64))

    @property
    def invertible(self) -> bool:
        """w_0 > 0 and every partial sum positive: the condition of eq. H5."""
        return bool(self.weights[0] > 0 and np.all(np.cumsum(self.weights) > 0))

    def initial_state(self, v0: float, rest: ArrayLike | None = None) -> Array:
        """State after the first sample v0 from ``rest`` (default zero, eq. H3), (m,)."""
        z = np.zeros_like(self.thresholds) if rest is None else np.asarray(rest, float)
        return np.minimum(np.maximum(z, v0 - self.thresholds), v0 + self.thresholds)

    def states(self, v: ArrayLike, state: ArrayLike | None = None) -> Array:
        """The play operators' outputs, (n, m) (eq. H1); ``state`` before the first sample."""
        return play(v, self.thresholds, state)

    def __call__(self, v: ArrayLike, state: ArrayLike | None = None) -> Array:
        """y_k = Σ w_i F_{r_i}[v]_k, (n,) (eq. H2)."""
        return self.states(v, state) @ self.weights

    def step(self, state: Array, v: float) -> Array:
        """The state after one more input sample v: eq. H1 for one k, (m,)."""
        return np.minimum(np.maximum(state, v - self.thresholds), v + self.thresholds)

    def output(self, state: Array) -> float:
        """y = Σ w_i z_i of a state."""
        return float(state @ self.weights)

    def inverse(self) -> PIOperator:
        """The exact inverse operator (eqs. H5, H6); raises when not invertible."""
        if not self.invertible:
            raise ModelError(f"PI weights {self.weights.tolist()}: not invertible (expected "
                             "w_0 > 0 and every partial sum positive)")
        return PIOperator(*inverse_parameters(self.thresholds, self.weights))

    def inverse_state(self, state: Array) -> Array:
        """The inverse operator's state matching a forward state z (eq. H7), (m,).

        z'_i = S_i z_i + Σ_{j>i} w_j z_j, i.e. Σ_j w_j z_max(i,j): the inverse driven by
        y = Σ w_j z_j along the same history holds this state. Also z'_0 = y.
        """
        w = self.weights
        s = np.cumsum(w)
        tail = np.concatenate((np.cumsum((w * state)[::-1])[::-1][1:], [0.0]))
        return s * state + tail

    def invert(self, y_desired: float, state: Array) -> float:
        """The input v that takes the forward operator from ``state`` to output
        ``y_desired`` in one sample: the inverse operator's output from the matching state
        (eq. H7), exact."""
        inv = self.inverse()
        return inv.output(inv.step(self.inverse_state(state), y_desired))


def loop_area(v: ArrayLike, y: ArrayLike) -> float:
    """Area ∮ y dv of a closed loop, by the trapezoidal (shoelace) sum; positive when the
    loop runs anticlockwise in the (v, y) plane, as a hysteresis loop (eq. H10).

    The samples should run over whole cycles (last ≈ first); the closing segment from the
    last sample back to the first is included.
    """
    x = np.asarray(v, dtype=float)
    z = np.asarray(y, dtype=float)
    xn, zn = np.roll(x, -1), np.roll(z, -1)
    return float(-0.5 * np.sum((xn - x) * (zn + z)))


def symmetric_loop_area(op: PIOperator, amplitude: float) -> float:
    """Closed form of the area of the loop driven between −A and A (eq. H11).

    A play operator of threshold r < A traces a parallelogram: horizontal edges of length
    2r at heights ±(A − r), area 2r · 2(A − r); one of r ≥ A does not move once the loop is
    entered. The loop of the sum is the weighted sum: Σ_{r_i<A} w_i 4 r_i (A − r_i).
    """
    r, w = op.thresholds, op.weights
    a = float(amplitude)
    return float(np.sum(np.where(r < a, w * 4 * r * (a - r), 0.0)))


def one_sided_loop_area(op: PIOperator, v_max: float) -> float:
    """Closed form of the area of the periodic loop between 0 and V_max (eq. H11 with
    A = V_max/2: the loop is the symmetric one translated by V_max/2)."""
    return symmetric_loop_area(op, 0.5 * float(v_max))


def loop_energy(area: float, stack: PZTStack) -> float:
    """The loop's area in the (free stroke, blocked force) plane, J: k_pzt β ∮ y dV
    (eq. H10 times the blocked force per volt), the energy per cycle the hysteresis takes
    from a stack whose force source k_pzt β V_eff works through its free stroke."""
    return float(stack.stiffness * stack.displacement_per_volt * area)


def loop_width(op: PIOperator, v_min: float, v_max: float,
               points: int = 2001) -> tuple[float, float]:
    """(largest width, stroke) of the periodic loop between v_min and v_max (eq. H12).

    The width is the descending branch's output minus the ascending one's at one input,
    the stroke the output's range over the loop; their ratio is the hysteresis fraction.
    Computed on ``points`` inputs per branch after one cycle to enter the loop (exact for
    the play operators' breakpoints on the grid; at most (v_max − v_min)/points off in v).
    """
    up = np.linspace(v_min, v_max, points)
    down = up[::-1]
    cycle = np.concatenate((up, down[1:], up[1:], down[1:]))
    y = op(cycle)
    n = points
    rising = y[2 * n - 2: 3 * n - 2]                 # the second ascent, v_min → v_max
    falling = y[3 * n - 3:][::-1]                    # the second descent, reversed
    return float(np.max(falling - rising)), float(np.max(y[2 * n - 2:]) - np.min(y[2 * n - 2:]))


@dataclass(frozen=True)
class CreepOperator:
    r"""Logarithmic creep as a sum of first-order modes (eqs. H8, H9).

    With τ_k = t_0 10^{k/p} on p modes per decade and c_k = e^{−t_0/τ_k}/p,

    .. math:: y_c(t) = \gamma \sum_k c_k\,(x_k(t) - x_k(0)), \qquad
              \tau_k \dot x_k = y(t) - x_k, \quad x_k(0) = y(0),

    whose response to a step Y of y is γ Y Σ c_k (1 − e^{−t/τ_k}): the trapezoidal rule,
    in ln τ, of the identity ln(1 + t/t_0) = ∫ (1 − e^{−t/τ}) e^{−t_0/τ} d ln τ (eq. H8).
    The rule's error is below 1e-6 of the law at p = 4 (the integrand is analytic in a
    strip of half-width π/2 in ln τ: error ~ e^{−π²p/ln 10}); the modes stop at 1000 times
    ``horizon``, so the law holds to within 5e-4 (t/τ_max/ln 10 ≤ 4.4e-4, times γY) up to
    the horizon; past it creep saturates. Modes start at rest with the input (the stack
    has rested at its initial state): no creep at t = 0.
    """

    gamma: float
    time: float
    horizon: float
    per_decade: int = 4
    taus: Array = field(init=False, repr=False)
    gains: Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not (self.time > 0 and self.horizon > 0 and self.per_decade >= 1):
            raise ModelError(f"creep time {self.time:g} s, horizon {self.horizon:g} s: "
                             "expected positive values")
        p = int(self.per_decade)
        top = math.ceil(p * (math.log10(max(self.horizon, self.time) / self.time) + 3))
        k = np.arange(-2 * p, top + 1)
        taus = self.time * 10.0 ** (k / p)
        object.__setattr__(self, "taus", taus)
        object.__setattr__(self, "gains", np.exp(-self.time / taus) / p)

    def step_response(self, t: ArrayLike) -> Array:
        """Creep after a unit step of y at t = 0, over γ: Σ c_k (1 − e^{−t/τ_k})."""
        tt = np.asarray(t, dtype=float)[..., None]
        return -np.expm1(-tt / self.taus) @ self.gains

    def modes(self, t: ArrayLike, y: ArrayLike) -> Array:
        """The modes x_k on the samples, (n, K): exact for y linear between samples."""
        tt = np.asarray(t, dtype=float)
        yy = np.asarray(y, dtype=float)
        x = np.empty((len(tt), len(self.taus)))
        x[0] = yy[0]
        if len(tt) < 2:
            return x
        h = np.diff(tt)
        if np.any(h <= 0):
            raise ModelError("creep: expected increasing sample times")
        uniform = np.allclose(h, h[0], rtol=1e-9, atol=0)
        dy = np.diff(yy)
        for k, tau in enumerate(self.taus):
            one_a = -np.expm1(-h / tau)                  # 1 − a
            g = tau * one_a / h                          # τ(1 − a)/h
            b = one_a * yy[:-1] + dy * (1.0 - g)         # first-order hold, exact
            if uniform:
                a = 1.0 - one_a[0]
                x[1:, k] = lfilter([1.0], [1.0, -a], b, zi=[a * x[0, k]])[0]
            else:
                acc = x[0, k]
                for i in range(len(h)):
                    acc = (1.0 - one_a[i]) * acc + b[i]
                    x[i + 1, k] = acc
        return x

    def __call__(self, t: ArrayLike, y: ArrayLike) -> Array:
        """y_c on the samples (eq. H9), (n,)."""
        x = self.modes(t, y)
        return self.gamma * ((x - x[0]) @ self.gains)


@dataclass(frozen=True)
class StackTransducer:
    """Voltage → free displacement of a stack with hysteresis and creep (eqs. H2, H9, H13).

    y = PI[V] + γ C[PI[V]]; the force source sees V_eff = y / β (eq. H13), β the stack's
    displacement per volt, so every model downstream of the stack is unchanged.
    """

    operator: PIOperator
    beta: float
    creep_gamma: float = 0.0
    creep_time: float = 0.1

    def creep(self, horizon: float) -> CreepOperator:
        """The creep operator valid up to ``horizon`` s."""
        return CreepOperator(self.creep_gamma, self.creep_time, horizon)

    def displacement(self, t: ArrayLike, v: ArrayLike, state: ArrayLike | None = None) -> Array:
        """Free displacement y(t) on the samples, m (eq. H2 plus eq. H9)."""
        tt = np.asarray(t, dtype=float)
        y = self.operator(v, state)
        if self.creep_gamma and len(tt) > 1:
            y = y + self.creep(float(tt[-1] - tt[0]))(tt - tt[0], y)
        return y

    def effective_voltage(self, t: ArrayLike, v: ArrayLike,
                          state: ArrayLike | None = None) -> Array:
        """V_eff = y / β on the samples, V (eq. H13)."""
        return self.displacement(t, v, state) / self.beta


def stack_transducer(stack: PZTStack) -> StackTransducer | None:
    """The transducer of a :class:`cellact.design.stack.PZTStack`, None without
    hysteresis."""
    h = stack.hysteresis
    if h is None:
        return None
    return StackTransducer(PIOperator.from_hysteresis(h), float(stack.displacement_per_volt),
                           float(h.creep), float(h.creep_time))
