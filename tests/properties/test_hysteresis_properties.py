"""Invariants of the Prandtl–Ishlinskii operator (docs/hysteresis.md), as hypothesis
properties: the exact inverse, the loop's area, wiping-out, rate independence and
monotonicity."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cellact.dynamics.hysteresis import (
    PIOperator,
    loop_area,
    one_sided_loop_area,
    symmetric_loop_area,
)

#: Tolerance of the exact inverse, relative to the signal's range: the inverse is exact
#: in arithmetic; its rounding is a few ulps per operator (measured ~1e-14).
INVERSE_RTOL = 1e-9


@st.composite
def operators(draw: st.DrawFn, positive: bool = True) -> PIOperator:
    """Random thresholds 0 < r_1 < ... ≤ 50 and weights (positive, or with negative ones
    keeping every partial sum ≥ 0.05 w_0, eq. H5)."""
    m = draw(st.integers(1, 9))
    gaps = draw(st.lists(st.floats(0.05, 10.0), min_size=m - 1, max_size=m - 1))
    r = np.concatenate(([0.0], np.cumsum(gaps)))
    w0 = draw(st.floats(0.05, 2.0))
    low = 0.0 if positive else -0.5
    rest = draw(st.lists(st.floats(low, 1.0), min_size=m - 1, max_size=m - 1))
    w = np.array([w0, *rest])
    s = np.cumsum(w)
    if not positive and np.any(s < 0.05 * w0):
        w = np.abs(w)
    return PIOperator(r, w)


@st.composite
def signals(draw: st.DrawFn, vertices: int = 12, scale: float = 60.0) -> np.ndarray:
    """A random piecewise-linear signal: random vertices, each segment sampled at 2 to 20
    points."""
    n = draw(st.integers(2, vertices))
    values = draw(st.lists(st.floats(-scale, scale), min_size=n, max_size=n))
    counts = draw(st.lists(st.integers(2, 20), min_size=n - 1, max_size=n - 1))
    pieces = [np.linspace(a, b, k)[:-1] for a, b, k in zip(values, values[1:], counts,
                                                           strict=False)]
    return np.concatenate([*pieces, [values[-1]]])


@settings(max_examples=30, deadline=None)
@given(op=operators(positive=False), v=signals())
def test_inverse_after_forward_is_the_identity(op, v):
    y = op(v)
    inv = op.inverse()
    back = inv(y)
    span = max(float(np.ptp(v)), float(np.max(np.abs(v))), 1.0)
    np.testing.assert_allclose(back, v, rtol=0, atol=INVERSE_RTOL * span)
    # and the other way: forward after inverse, from the matching states (eq. H7)
    np.testing.assert_allclose(op(inv(y)), y, rtol=0,
                               atol=INVERSE_RTOL * max(float(np.max(np.abs(y))), 1e-30))
    np.testing.assert_allclose(inv.states(y)[-1], op.inverse_state(op.states(v)[-1]),
                               rtol=0, atol=INVERSE_RTOL * span * float(np.sum(np.abs(op.weights))))


def _with_kinks(lo: float, hi: float, kinks: np.ndarray, points: int = 50) -> np.ndarray:
    """lo → hi (or down) sampled so that every breakpoint of the branch is a sample: the
    trapezoidal area is then exact (the branches are piecewise linear)."""
    inside = kinks[(kinks > min(lo, hi)) & (kinks < max(lo, hi))]
    grid = np.unique(np.concatenate((np.linspace(lo, hi, points), inside)))
    return grid if hi > lo else grid[::-1]


@settings(max_examples=30, deadline=None)
@given(op=operators(), amplitude=st.floats(0.5, 80.0))
def test_symmetric_loop_area_is_the_closed_form(op, amplitude):
    a, r = amplitude, op.thresholds
    kinks = np.concatenate((a - 2 * r, -a + 2 * r))
    enter = np.concatenate((_with_kinks(0, a, kinks), _with_kinks(a, -a, kinks)[1:]))
    cycle = np.concatenate((_with_kinks(-a, a, kinks), _with_kinks(a, -a, kinks)[1:]))
    y = op(np.concatenate((enter, cycle[1:])))[len(enter) - 1:]
    expected = symmetric_loop_area(op, a)
    np.testing.assert_allclose(loop_area(cycle, y), expected, rtol=1e-9,
                               atol=1e-12 * a * a * float(np.sum(op.weights)))
    assert expected == np.sum(np.where(r < a, op.weights * 4 * r * (a - r), 0.0))


@settings(max_examples=30, deadline=None)
@given(op=operators(), v_max=st.floats(1.0, 150.0))
def test_one_sided_loop_area_is_the_closed_form(op, v_max):
    r = op.thresholds
    kinks = np.concatenate((v_max - 2 * r, 2 * r))
    first = np.concatenate((_with_kinks(0, v_max, kinks), _with_kinks(v_max, 0, kinks)[1:]))
    cycle = np.concatenate((_with_kinks(0, v_max, kinks), _with_kinks(v_max, 0, kinks)[1:]))
    y = op(np.concatenate((first, cycle[1:])))[len(first) - 1:]
    np.testing.assert_allclose(loop_area(cycle, y), one_sided_loop_area(op, v_max), rtol=1e-9,
                               atol=1e-12 * v_max * v_max * float(np.sum(op.weights)))


@settings(max_examples=30, deadline=None)
@given(op=operators(positive=False), history=signals(), future=signals(),
       data=st.data())
def test_wiping_out_a_closed_inner_loop_is_forgotten(op, history, future, data):
    """Rise to a maximum M, fall to p: any excursion within [p, M] that returns to p leaves
    the state it found, so the future output is the one without it (return-point memory)."""
    top = float(np.max(history)) + data.draw(st.floats(0.0, 20.0))
    p = top - data.draw(st.floats(0.1, 60.0))
    inner = data.draw(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=6))
    loop = np.concatenate([np.linspace(p, p + f * (top - p), 7) for f in inner] + [[p]])
    base = np.concatenate((history, [top, p]))
    fut = future + p - future[0]
    plain = op(np.concatenate((base, fut)))[len(base):]
    looped = op(np.concatenate((base, loop, fut)))[len(base) + len(loop):]
    np.testing.assert_allclose(looped, plain, rtol=0, atol=1e-12 * (1 + np.max(np.abs(plain))))
    # the state itself is restored
    np.testing.assert_allclose(op.states(np.concatenate((base, loop)))[-1],
                               op.states(base)[-1], rtol=0, atol=1e-12 * (1 + abs(top)))


@settings(max_examples=30, deadline=None)
@given(op=operators(positive=False), v=signals(), data=st.data())
def test_rate_independence(op, v, data):
    """Resampling each monotone segment (more or fewer samples, any timing) leaves the
    output at the shared turning points unchanged."""
    turning = np.concatenate(([0], 1 + np.flatnonzero(np.diff(np.sign(np.diff(v))) != 0),
                              [len(v) - 1]))
    vertices = v[turning]
    counts = data.draw(st.lists(st.integers(2, 40), min_size=len(vertices) - 1,
                                max_size=len(vertices) - 1))
    pieces, where, at = [], [0], 0
    for a, b, k in zip(vertices, vertices[1:], counts, strict=False):
        pieces.append(np.linspace(a, b, k)[:-1])
        at += k - 1
        where.append(at)
    resampled = np.concatenate([*pieces, [vertices[-1]]])
    np.testing.assert_allclose(op(resampled)[where], op(v)[turning], rtol=0,
                               atol=1e-12 * (1 + float(np.max(np.abs(op(v))))))


@settings(max_examples=30, deadline=None)
@given(op=operators(), v=signals(), lift=st.lists(st.floats(0.0, 30.0), min_size=1,
                                                  max_size=1))
def test_monotone_in_the_input(op, v, lift):
    """With positive weights the operator preserves order: v1 ≤ v2 ⇒ PI[v1] ≤ PI[v2]; and
    on a monotone input its output is monotone."""
    bump = np.abs(np.sin(np.arange(len(v)) * 0.7)) * lift[0]
    y1, y2 = op(v), op(v + bump)
    assert np.all(y2 >= y1 - 1e-12 * (1 + np.max(np.abs(y1))))
    ramp = np.sort(v)
    assert np.all(np.diff(op(ramp)) >= -1e-12 * (1 + np.max(np.abs(y1))))
