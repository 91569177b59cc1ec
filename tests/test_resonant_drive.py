"""The resonant drive run to steady state, and the compensator in factored form.

Kept apart from test_servo.py (whose CLI tests another change edits)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cellact import designs
from cellact.analysis.closed_loop import cycle_amplitudes, resonant_drive
from cellact.analysis.frequency import frequency_response
from cellact.analysis.servo import factor_compensator, format_compensator
from cellact.design.compensator import PAPER_COMPENSATOR, Rational, parse_compensator
from cellact.design.paths import with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import ModelError

# ----- the resonant drive -------------------------------------------------------------------


def test_cycle_amplitudes_exact_with_few_samples_a_cycle():
    t = np.arange(0.0, 4.0, 1 / 90.0)              # 5.2 samples a cycle at 17.3 Hz
    psi = 2 * np.pi * 17.3 * t + 0.3
    y = 2e-3 * np.sin(psi - 1.1) + 1e-4            # a lag and an offset
    times, amp = cycle_amplitudes(t, psi, y)
    assert len(amp) >= 10
    np.testing.assert_allclose(amp, 2e-3, rtol=1e-10)
    assert np.all(np.diff(times) > 0)
    # a growing envelope is followed
    _, grow = cycle_amplitudes(t, psi, (1 + t) * np.sin(psi))
    assert np.all(np.diff(grow) > 0)


@pytest.fixture(scope="module")
def drive():
    design = designs.load("flapping_wing", ["damping.ratio=0.05"])
    calls: list[tuple[float, float]] = []
    rd = resonant_drive(design, 12.0, 0.5, 0.9e-3, sample_rate=250.0,
                        progress=lambda done, planned: calls.append((done, planned)))
    return design, rd, calls


def test_steady_amplitude_equals_the_linear_models_peak(drive):
    """The PLL's settled amplitude against an independent value: the drive amplitude
    times the peak of the linear model's |H| (a fine grid here, no interpolation), 2 %."""
    design, rd, _ = drive
    assert rd.settled
    after = linearize(with_values(design, {"load.wing_mass": 0.9e-3}),
                      bias_voltage=design.stack.max_voltage / 2)
    f = np.linspace(0.8 * rd.natural_frequency_hz[1], 1.25 * rd.natural_frequency_hz[1], 20001)
    h = frequency_response(after, f, "voltage", "load_1", markers=False).response[0]
    peak = 0.5 * float(np.max(np.abs(h)))
    assert rd.amplitude == pytest.approx(peak, rel=0.02)
    assert rd.linear_peak_amplitude == pytest.approx(peak, rel=1e-4)
    assert rd.linear_amplitude == pytest.approx(rd.amplitude, rel=0.02)
    assert rd.frequency_hz[-1] == pytest.approx(rd.natural_frequency_hz[1], rel=0.01)
    assert rd.amplification == pytest.approx(rd.amplitude / rd.fixed_amplitude)


def test_progress_reaches_the_end(drive):
    _, rd, calls = drive
    done = [c[0] for c in calls]
    assert len(calls) >= 3 and np.all(np.diff(done) > 0)
    assert calls[-1] == (pytest.approx(rd.time[-1]), pytest.approx(rd.time[-1]))


def test_an_unsettled_run_says_so():
    """Without room to settle (the PLL has not reached the new mode), the run says so."""
    design = designs.load("flapping_wing")
    rd = resonant_drive(design, 4.0, 0.5, 0.9e-3, sample_rate=250.0, max_duration=4.0)
    assert not rd.settled
    assert rd.time[-1] == pytest.approx(4.0)


def test_a_run_that_settles_late_is_extended():
    """1 % damping (time constant 0.65 s): at the requested 2 s the amplitude still grows
    by 5 %; the run goes on until it settles."""
    rd = resonant_drive(designs.load("flapping_wing"), 2.0, 0.5, None, sample_rate=250.0)
    assert rd.settled and rd.time[-1] > 2.0
    assert rd.envelope[np.searchsorted(rd.envelope_time, 2.0)] < 0.97 * rd.amplitude
    assert rd.amplitude == pytest.approx(rd.linear_amplitude, rel=0.02)


@pytest.mark.parametrize("kwargs, message", [
    ({"duration": 0.0}, "--duration 0 s"),
    ({"tolerance": 0.0}, "tolerance 0"),
    ({"amplitude_v": 80.0}, "--amplitude 80 V"),
])
def test_bad_resonant_drive_arguments(kwargs, message):
    args = {"duration": 4.0, "amplitude_v": 0.5, "wing_mass": None, **kwargs}
    with pytest.raises(ModelError, match=message):
        resonant_drive(designs.load("flapping_wing"), **args)


# ----- the compensator in factored form -----------------------------------------------------
def test_factored_form_of_a_hand_worked_compensator():
    """C = 5 (30 s + 1) / (s (0.006 s + 1)): K = 5, one integrator, a zero at 1/30 rad/s
    (5.305 mHz), a pole at 1/0.006 rad/s (26.53 Hz)."""
    c = parse_compensator("5*(30*s + 1)/(s*(0.006*s + 1))")
    fc = factor_compensator(c)
    assert fc.gain == pytest.approx(5.0, rel=1e-12)
    assert fc.integrators == 1
    np.testing.assert_allclose(fc.zeros, [-1 / 30], rtol=1e-12)
    np.testing.assert_allclose(fc.poles, [-1 / 0.006], rtol=1e-12)
    assert format_compensator(fc) == ("C(s) = 5 · (1 + s/(2π·5.305 mHz)) / "
                                      "(s · (1 + s/(2π·26.53 Hz)))")
    s = 2j * np.pi * np.geomspace(1e-3, 1e3, 13)
    np.testing.assert_allclose(fc(s), c(s), rtol=1e-10)


def test_factored_form_of_the_papers_compensator():
    fc = factor_compensator(parse_compensator(PAPER_COMPENSATOR))
    assert fc.gain == pytest.approx(1e9, rel=1e-12)
    assert fc.integrators == 4
    np.testing.assert_allclose(fc.poles, [-1 / 0.006] * 3, rtol=1e-9)  # the triple pole
    assert format_compensator(fc) == ("C(s) = 1×10⁹ · (1 + s/(2π·5.305 mHz)) / "
                                      "(s⁴ · (1 + s/(2π·26.53 Hz))³)")


def test_factored_form_of_factors_with_a_notch():
    """Factors as design_compensator returns them: gain and integrator, a notch at 24 Hz
    (zeros ζ = 0.02, poles ζ = 0.7), a roll-off at 300 Hz, a right-half-plane zero."""
    w = 2 * math.pi * 24.0
    factors = [Rational(np.array([2.3]), np.array([1.0, 0.0])),
               Rational(np.array([1 / w**2, 2 * 0.02 / w, 1.0]),
                        np.array([1 / w**2, 2 * 0.7 / w, 1.0])),
               Rational(np.array([1.0]), np.array([1 / (2 * math.pi * 300.0), 1.0])),
               Rational(np.array([-1 / (2 * math.pi * 40.0), 1.0]),
                        np.array([1 / (2 * math.pi * 1000.0), 1.0]))]
    fc = factor_compensator(factors)
    assert fc.gain == pytest.approx(2.3) and fc.integrators == 1
    text = format_compensator(factors)
    assert text == ("C(s) = 2.3 · (1 + 2·0.02·s/(2π·24 Hz) + (s/(2π·24 Hz))²) · "
                    "(1 - s/(2π·40 Hz)) / "
                    "(s · (1 + 2·0.7·s/(2π·24 Hz) + (s/(2π·24 Hz))²) · (1 + s/(2π·300 Hz)) · "
                    "(1 + s/(2π·1 kHz)))")
    s = 2j * np.pi * np.geomspace(0.1, 1e4, 17)
    expected = np.ones_like(s)
    for f in factors:
        expected = expected * f(s)
    np.testing.assert_allclose(fc(s), expected, rtol=1e-9)


def test_factored_form_of_a_differentiator_and_a_zero_compensator():
    assert format_compensator(parse_compensator("3*s/(s + 10)")) == (
        "C(s) = 0.3 · s / (1 + s/(2π·1.592 Hz))")
    with pytest.raises(ModelError, match="zero numerator"):
        factor_compensator(Rational(np.array([0.0]), np.array([1.0])))
