"""Figures: every axis labelled with its unit, every line labelled, one phase convention, the
Nyquist views, mode shapes without overlap, the wing drawn, interpolated resonance peaks."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from cellact import designs
from cellact.analysis.closed_loop import ResonantDrive
from cellact.analysis.frequency import (
    FrequencyResponse,
    frequency_response,
    interpolated_peak,
    log_grid,
)
from cellact.analysis.modes import analyze_modes
from cellact.analysis.servo import LoopAnalysis
from cellact.design.compensator import Rational
from cellact.dynamics.formulations import linearize
from cellact.errors import ModelError
from cellact.plots.control import loop_figure, resonance_figure
from cellact.plots.dynamics import PHASE_LABEL, bode_figure, mode_shapes_figure, wrapped_phase
from cellact.plots.identify import fit_figure, frf_figure


def _resonance(f: np.ndarray, fn: float = 100.0, zeta: float = 0.01) -> np.ndarray:
    return 1.0 / (1 - (f / fn) ** 2 + 2j * zeta * f / fn)


def _visible_axes(fig: Figure) -> list[Axes]:
    return [ax for ax in fig.axes if ax.get_visible()]


def _check_labels(fig: Figure) -> None:
    """Every visible axis has a label naming a unit in parentheses (x too, unless it is a
    drawing's blank axis or shares the one below), every data line a label."""
    for ax in _visible_axes(fig):
        assert "(" in ax.get_ylabel() and ")" in ax.get_ylabel(), ax.get_ylabel()
        for line in ax.get_lines():
            label = str(line.get_label())
            assert label and not label.startswith("_"), (ax.get_ylabel(), label)


# ----- peak interpolation (analysis.frequency) ---------------------------------------------
def test_interpolated_peak_of_a_coarsely_sampled_resonance():
    zeta, fn = 0.01, 100.0
    f = np.geomspace(10.0, 1000.0, 400)  # a step of 1.2 % in f, over ζ
    h = _resonance(f, fn, zeta)
    true_f, true_h = fn * math.sqrt(1 - 2 * zeta**2), 1 / (2 * zeta * math.sqrt(1 - zeta**2))
    fp, hp = interpolated_peak(f, h)
    assert np.max(np.abs(h)) < 0.9 * true_h          # the largest sample is far below
    assert hp == pytest.approx(true_h, rel=1e-2)
    assert fp == pytest.approx(true_f, rel=1e-3)
    assert interpolated_peak(f, np.abs(h)) == (fp, hp)  # |H| or H alike


def test_interpolated_peak_near_a_given_frequency_and_at_the_edge():
    f = np.geomspace(10.0, 1000.0, 2000)
    h = _resonance(f, 50.0, 0.02) + 0.5 * _resonance(f, 300.0, 0.02)
    low, high = interpolated_peak(f, h, near_hz=45.0), interpolated_peak(f, h, near_hz=280.0)
    assert low[0] == pytest.approx(50.0, rel=2e-3)
    assert high[0] == pytest.approx(300.0, rel=2e-3)
    rising = np.linspace(1.0, 2.0, 5)
    assert interpolated_peak(np.arange(1.0, 6.0), rising) == (5.0, 2.0)


@pytest.mark.parametrize("f, h, message", [
    (np.arange(1.0, 4.0), np.ones(2), "expected one value per frequency"),
    (np.arange(1.0, 4.0), np.zeros(3), "zero or not finite"),
])
def test_interpolated_peak_bad_input(f, h, message):
    with pytest.raises(ModelError, match=message):
        interpolated_peak(f, h)


# ----- phase convention --------------------------------------------------------------------
def test_wrapped_phase_breaks_the_line_at_each_wrap():
    f = np.geomspace(1.0, 1000.0, 500)
    h = np.exp(-1j * 2 * np.pi * f / 200.0)  # a delay: the phase falls by 5 turns
    x, p = wrapped_phase(f, h)
    finite = p[np.isfinite(p)]
    assert np.all((finite > -180.0) & (finite <= 180.0))
    assert np.count_nonzero(np.isnan(p)) == len(x) - len(f) >= 4
    assert np.all(np.diff(x) > 0)
    x2, p2 = wrapped_phase(f, _resonance(f))  # 0 to -180: no wrap, no break
    assert len(x2) == len(f) and np.all(np.isfinite(p2))


@pytest.fixture(scope="module")
def prototype_response() -> FrequencyResponse:
    return frequency_response(linearize(designs.load("paper_prototype")),
                              log_grid(0.3, 500.0, 300))


def test_bode_markers_at_interpolated_peaks_with_a_legend(prototype_response):
    fr = prototype_response
    fig = bode_figure(fr, ["derived formulation"])
    _check_labels(fig)
    mag, ph = fig.axes
    assert ph.get_ylabel() == PHASE_LABEL
    peaks = [ln for ln in mag.get_lines() if "resonance peaks" in str(ln.get_label())]
    assert len(peaks) == 1
    marked = peaks[0].get_ydata()
    h = fr.response[0]
    for fn, db in zip(fr.resonances_hz[0], marked, strict=True):
        fp, hp = interpolated_peak(fr.frequency_hz, h, near_hz=fn)
        assert db == pytest.approx(20 * math.log10(hp))
    assert max(marked) > fr.magnitude_db[0].max()  # above the largest sample
    legend = [t.get_text() for t in mag.get_legend().get_texts()]
    assert "resonance (peak, interpolated)" in legend and "antiresonance (zero)" in legend
    for line in ph.get_lines():
        y = np.asarray(line.get_ydata(), dtype=float)
        assert np.all(np.abs(y[np.isfinite(y)]) <= 180.0)


def test_measured_and_fitted_phase_in_the_same_convention():
    f = np.geomspace(1.0, 500.0, 400)
    model = _resonance(f, 40.0, 0.03) * np.exp(-1j * f / 20.0)   # a delay: past -1500°
    measured = model * (1 + 0.01 * np.cos(f))
    frf = SimpleNamespace(frequency_hz=f, response=measured, coherence=np.ones_like(f),
                          unit="m/V", estimator="H1")
    result = SimpleNamespace(model_response=model, weights=np.ones_like(f))
    for fig in (frf_figure(frf), fit_figure(frf, result)):
        _check_labels(fig)
        ph = fig.axes[1]
        assert ph.get_ylabel() == PHASE_LABEL
        for line in ph.get_lines():
            y = np.asarray(line.get_ydata(), dtype=float)
            assert np.all(np.abs(y[np.isfinite(y)]) <= 180.0)


# ----- Nyquist ---------------------------------------------------------------------------
def _loop_analysis() -> LoopAnalysis:
    return LoopAnalysis(compensator=Rational(np.array([1.0]), np.array([1.0])), input="force",
                        output="load_1", sign=1, stable=True,
                        closed_loop_poles=np.array([-1.0 + 0j]), gain_margins_db=(12.0,),
                        phase_crossover_hz=(20.0,), phase_margins_deg=(50.0,),
                        crossover_hz=(1.0,), step=None)


def test_loop_figure_full_and_near_views():
    f = np.geomspace(0.01, 1000.0, 2000)
    s = 2j * np.pi * f
    loop = 2 * np.pi * 1.0 / s / (1 + s / (2 * np.pi * 3.0)) * _resonance(f, 24.0, 0.01)
    fig = loop_figure(f, loop, _loop_analysis(), "test loop")
    _check_labels(fig)
    mag, ph, full, near = fig.axes
    assert ph.get_ylabel() == PHASE_LABEL
    for ax in (full, near):
        assert ax.get_aspect() == 1.0
        crit = [ln for ln in ax.get_lines() if "critical point" in str(ln.get_label())]
        assert len(crit) == 1
        assert len(ax.get_xticks()) <= 8 and len(ax.get_yticks()) <= 8
    assert crit[0].get_xydata().tolist() == [[-1.0, 0.0]]
    x0, x1 = near.get_xlim()
    assert x0 < -1 < x1 and x1 - x0 <= 5
    labels = [str(ln.get_label()) for ln in mag.get_lines()]
    assert "gain crossover 1 Hz" in labels and "phase crossover 20 Hz" in labels


# ----- mode shapes ---------------------------------------------------------------------------
def _modes_figure(name: str) -> tuple[Figure, object]:
    design = designs.load(name)
    result = analyze_modes(linearize(design))
    outer = design.outermost
    return mode_shapes_figure(result, outer.theta0, outer.oblique_link_length), result


def test_chain_mode_shapes_are_unit_strokes_one_panel_each():
    fig, result = _modes_figure("muscle_chain")
    _check_labels(fig)
    axes = _visible_axes(fig)
    assert len(axes) == 6 == min(6, len(result.modes))
    for ax, mode in zip(sorted(axes, key=lambda a: int(a.get_title(loc="left").split()[1][:-1])),
                        result.modes, strict=False):
        assert f"{mode.frequency_hz:.4g} Hz" in ax.get_title(loc="left")
        strokes = [ln for ln in ax.get_lines() if "unit strokes" in str(ln.get_label())]
        assert len(strokes) == 1
        x, y = strokes[0].get_data()
        assert list(x) == [1, 2, 3, 4, 5]
        assert np.max(np.abs(y)) == pytest.approx(1.0)
    assert all(ax.get_xlabel() for ax in axes if ax.get_subplotspec().is_last_row())


def test_the_wing_is_drawn_in_each_mode():
    fig, result = _modes_figure("flapping_wing")
    axes = _visible_axes(fig)
    assert len(axes) == len(result.modes) == 3
    for ax, mode in zip(axes, result.modes, strict=True):
        assert f"wing / output {mode.load_shape[0]:+.3g}" in ax.get_title()
        wing = [p for p in ax.patches if p.get_facecolor()[:3] == pytest.approx(
            (0.17254901960784313, 0.6274509803921569, 0.17254901960784313))]
        assert len(wing) == 1
    # the wing mode: the wing moves many times the output
    assert abs(result.modes[0].load_shape[0]) > 5
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "wing" in labels and "coupling mass" in labels


# ----- resonant drive ------------------------------------------------------------------------
def test_resonance_figure_shows_the_amplitudes():
    t = np.linspace(0.0, 10.0, 2001)
    f = np.where(t < 5, 24.0, 17.0)
    rd = ResonantDrive(time=t, frequency_hz=f, output=1e-3 * np.sin(2 * np.pi * f * t),
                       fixed_output=2e-5 * np.sin(2 * np.pi * 24 * t), fixed_frequency_hz=24.0,
                       natural_frequency_hz=(24.0, 17.0), change_time=5.0, amplitude=1e-3,
                       fixed_amplitude=2e-5, envelope_time=t[::100], envelope=np.full(21, 1e-3),
                       settled=True, linear_amplitude=0.99e-3, linear_peak_amplitude=1e-3)
    fig = resonance_figure(rd)
    _check_labels(fig)
    labels = [str(ln.get_label()) for ax in fig.axes for ln in ax.get_lines()]
    assert any(lb.startswith("linear model at 17 Hz: 0.99 mm") for lb in labels)
    assert any(lb.startswith("PLL amplitude") for lb in labels)
    assert "50x" in fig.axes[0].get_title()


def test_figures_are_deterministic(prototype_response):
    a, b = (bode_figure(prototype_response) for _ in range(2))
    for la, lb in zip(a.axes[0].get_lines(), b.axes[0].get_lines(), strict=True):
        assert la.get_color() == lb.get_color()
        np.testing.assert_array_equal(la.get_xydata(), lb.get_xydata())
