"""Fits of time records, from the shipped file's values to truths 10x away (issue 10).

Each record is what a user would measure: 24 s at 2.5 kHz of 2 s rest, a 20 s linear
chirp from 1 Hz to 1.2 kHz within the linear range (0-0.5 V, cellact's default level), and
2 s rest (without the rest, the chirp's lowest frequencies fall under the rising edge of the
first Welch window only: see cellact.measure.frf); sensor noise of 0.2 % of the output's
RMS; 2 % damping. The records are made by integrating the linear model's state space
exactly for an input linear between samples (:func:`foh_response`, scipy's ``lsim``
method, mode by mode at C speed), at 64x the sample rate so that the 1.2 kHz end of the
chirp is followed to 1e-4 (at 8x the discretization alone put f0/V 0.24 % low), rather
than by ``simulate``, which runs the nonlinear model beside it (about 65 s a record); the
model is the same.

The estimate is cellact's default (Welch, 11 averages of 4 s); the fit starts from
paper_prototype.toml's values. Measured (2 cores): each fit 2-10 s.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lfilter, lsim

from cellact import designs
from cellact.analysis.fit import fit_model
from cellact.analysis.signals import chirp
from cellact.dynamics.formulations import linearize
from cellact.measure.frf import estimate_frf
from cellact.measure.records import TimeRecord

FS, DURATION, REST, OVERSAMPLE = 2500.0, 24.0, 2.0, 64
SETS = ["damping.ratio=0.02"]
METHOD = "linear"  # a logarithmic chirp gives the top decade too little energy: k_y x10 off 3.7 %


def foh_response(ss, u: np.ndarray, dt: float) -> np.ndarray:
    """The output of ``ss`` (single input and output, at rest at t = 0) to ``u`` sampled
    every ``dt`` and linear between samples, exactly: in the modes ξ' = λξ + b u of A, over
    one step ξ₁ = z ξ₀ + (I₀ − I₁) u₀ + I₁ u₁ with z = e^{λΔ}, I₀ = (z − 1)/λ and
    I₁ = (z − 1 − λΔ)/(λ²Δ), one first-order filter per mode."""
    lam, vec = np.linalg.eig(ss.A)
    b = np.linalg.solve(vec, ss.B[:, 0])
    c = ss.C[0] @ vec
    y = np.zeros(len(u))
    for lk, bk, ck in zip(lam, b, c, strict=True):
        z = np.exp(lk * dt)
        i0, i1 = (z - 1) / lk, (z - 1 - lk * dt) / (lk**2 * dt)
        xi = lfilter([0.0, i0 - i1], [1.0, -z], u.astype(complex)) + \
            lfilter([0.0, i1], [1.0, -z], np.concatenate([u[1:], [u[-1]]]).astype(complex))
        y += (ck * bk * xi).real
    return y + ss.D[0, 0] * u


def chirp_record(design, noise: float = 0.002, seed: int = 1) -> TimeRecord:
    """The record of the module docstring."""
    ss = linearize(design).state_space()
    fine = np.arange(int(DURATION * FS * OVERSAMPLE) + 1) / (FS * OVERSAMPLE)
    sweep = DURATION - 2 * REST
    v = chirp(sweep, 1.0, 1200.0, 0.0, 0.5, METHOD).voltage(
        np.clip(fine - REST, 0.0, sweep))
    v = np.where((fine >= REST) & (fine <= DURATION - REST), v, 0.0)
    y = foh_response(ss, v, 1.0 / (FS * OVERSAMPLE))
    t, v, y = fine[::OVERSAMPLE], v[::OVERSAMPLE], y[::OVERSAMPLE]
    rng = np.random.default_rng(seed)
    return TimeRecord(t, v, y + noise * np.std(y) * rng.normal(size=y.shape), "synthetic")


START = {"layer2.k_x": 12e3, "layer2.k_y": 4.3e3}  # paper_prototype.toml
#: Where an interval is narrower than this (relative), it is held to this width: with noise
#: the fit has a bias of order σ² that a linearised bootstrap cannot show, measured at
#: -2.4e-4 to -4.6e-4 in k_x for k_y /10 over three noise seeds (0 without noise), against
#: bootstrap intervals of ±2e-4 there.
FLOOR = 1e-3


def inside(true: float, interval: tuple[float, float]) -> bool:
    """``true`` within ``interval``, widened about its middle to :data:`FLOOR` x ``true``
    where narrower."""
    lo, hi = interval
    half = max(0.0, FLOOR * true - (hi - lo)) / 2
    return lo - half <= true <= hi + half


CASES = {"k_x x10": {"layer2.k_x": 120e3}, "k_x /10": {"layer2.k_x": 1.2e3},
         "k_y x10": {"layer2.k_y": 43e3}, "k_y /10": {"layer2.k_y": 430.0}}


@pytest.mark.parametrize("case", list(CASES))
def test_time_record_fit_from_ten_times_off(case):
    truth_values = {**START, **CASES[case]}
    truth = designs.load("paper_prototype", [*SETS, *(f"{k}={v} N/m"
                                                      for k, v in truth_values.items())])
    frf = estimate_frf(chirp_record(truth), fmin=1.0)
    assert frf.averages >= 8 and not frf.warnings
    result = fit_model(designs.load("paper_prototype", SETS), frf, ["k_x", "k_y"])
    for value, true, interval in zip(result.values, truth_values.values(),
                                     result.bootstrap_ci95, strict=True):
        assert value == pytest.approx(true, rel=0.03)
        assert inside(true, interval), (case, value, true, interval)
    assert result.bootstrap_samples == 200


ALL = ["k_x", "k_y", "zeta_1", "zeta_2", "force_per_volt"]
#: Truths 10x away in f0/V, and per-mode damping away from the file's 2 %: all five fitted.
FULL_CASES = {"f0/V x10": ["drive.force_per_volt=0.62 N/V"],
              "f0/V /10": ["drive.force_per_volt=0.0062 N/V"],
              "zeta_1 x3, zeta_2 /2": ["damping.mode_ratios=[0.06, 0.01]"],
              "k_x /10": ["layer2.k_x=1.2 N/mm"]}


def _truth_values(design, names):
    from cellact.design.paths import field_at, resolve_parameter

    return [field_at(design, resolve_parameter(design, n))[0] for n in names]


@pytest.mark.parametrize("case", list(FULL_CASES))
def test_stiffness_damping_and_gain_together(case):
    """k_x, k_y, ζ_1, ζ_2 and f0/V fitted at once, through the estimate (fit_model's
    default): every value within 3 % and inside its bootstrap interval."""
    truth = designs.load("paper_prototype", [*SETS, *FULL_CASES[case]])
    frf = estimate_frf(chirp_record(truth), fmin=1.0)
    result = fit_model(designs.load("paper_prototype", SETS), frf, ALL)
    for name, value, true, interval in zip(ALL, result.values, _truth_values(truth, ALL),
                                           result.bootstrap_ci95, strict=True):
        assert value == pytest.approx(true, rel=0.03), name
        assert inside(true, interval), (case, name, value, true, interval)


def test_noise_limited_damping_is_reported_as_such():
    """k_y x10 puts mode 2 at 891 Hz, where the sensor noise is as large as the response:
    the stiffnesses and f0/V still fit within 3 %, ζ_1 does not (14 % low, measured), and
    its bootstrap interval says so by holding the truth and spanning more than ±10 %."""
    truth = designs.load("paper_prototype", [*SETS, "layer2.k_y=43 N/mm"])
    frf = estimate_frf(chirp_record(truth), fmin=1.0)
    result = fit_model(designs.load("paper_prototype", SETS), frf, ALL)
    values = dict(zip(ALL, zip(result.values, _truth_values(truth, ALL),
                               result.bootstrap_ci95, strict=True), strict=True))
    for name in ("k_x", "k_y", "force_per_volt"):
        value, true, _ = values[name]
        assert value == pytest.approx(true, rel=0.03), name
    for name in ("zeta_1", "zeta_2"):
        _, true, interval = values[name]
        assert inside(true, interval), name
    _, true, (lo, hi) = values["zeta_1"]
    assert hi - lo > 0.2 * true


def test_few_averages_warn():
    truth = designs.load("paper_prototype", SETS)
    record = chirp_record(truth)
    frf = estimate_frf(record, fmin=1.0, segment_s=12.0)
    assert frf.averages == 3
    assert "coherence is close to 1" in frf.warnings[0]
    assert frf.provenance["averages"] == "3"


def test_foh_response_is_lsim():
    """The mode-by-mode integration equals scipy's lsim (FOH) on the same samples."""
    ss = linearize(designs.load("paper_prototype", SETS)).state_space()
    t = np.arange(4000) / 20e3
    u = np.sin(2 * np.pi * 60 * t) + 0.3 * np.sin(2 * np.pi * 700 * t**2)
    _, y, _ = lsim((ss.A, ss.B, ss.C, ss.D), u, t, interp=True)
    np.testing.assert_allclose(foh_response(ss, u, t[1]), y, rtol=0, atol=1e-9 * np.ptp(y))


def test_mode_ratio_keys():
    """zeta_K and damping.mode_ratios[K-1] name one value; past the list it stands at
    damping.ratio, and setting it writes the whole list."""
    from cellact.design.paths import field_at, resolve_parameter, with_values

    design = designs.load("paper_prototype", SETS)
    assert resolve_parameter(design, "zeta_2") == "damping.mode_ratios[1]"
    assert field_at(design, "damping.mode_ratios[1]")[0] == 0.02
    changed = with_values(design, {"damping.mode_ratios[1]": 0.05})
    assert changed.damping.mode_ratios == (0.02, 0.05)
    modal = linearize(changed).modal_damping
    np.testing.assert_allclose(modal.ratios_for(modal.omega), [0.02, 0.05])
    again = designs.load("paper_prototype", [*SETS, "damping.mode_ratios=[0.02, 0.05]"])
    assert again.damping == changed.damping
