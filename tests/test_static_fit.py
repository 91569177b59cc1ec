"""Static identification (cellact.analysis.static_fit): values from a measured stroke and
blocked force, with intervals from the stated uncertainties."""

from __future__ import annotations

import math

import pytest

from cellact import designs
from cellact.analysis.static_fit import StaticMeasurement, fit_statics
from cellact.errors import DesignError, ModelError
from cellact.statics.performance import analyze_statics

FIRST_LAYER = ["layer1.blocked_force", "layer1.free_displacement"]


def test_recovers_a_known_first_layer():
    """Measurements made by the model of a known design are met exactly, and the truth lies
    inside the interval."""
    truth = designs.load("paper_prototype", ["layer1.blocked_force=20 N",
                                             "layer1.free_displacement=90 um"])
    r = analyze_statics(truth)
    stroke, force = r.free_displacement.compliant, r.blocked_force
    result = fit_statics(designs.paper_prototype(),
                         [StaticMeasurement("stroke", stroke, 0.02 * stroke),
                          StaticMeasurement("blocked_force", force, 0.05 * force)],
                         FIRST_LAYER)
    assert result.values == pytest.approx((20.0, 90e-6), rel=1e-6)
    for (lo, hi), true in zip(result.ci95, (20.0, 90e-6), strict=True):
        assert lo < true < hi
    assert result.after == pytest.approx((stroke, force), rel=1e-9)
    assert result.chi2_reduced is None  # as many measurements as values


def test_one_value_one_measurement_interval_is_the_propagated_uncertainty():
    """Blocked force alone from the blocked force: the 95 % interval is the measurement's
    relative 1σ propagated through the model's sensitivity S = d ln F / d ln p (here by a
    central difference in the test, independent of the fit's Jacobian): exp(±1.96 σ_r / S)."""
    design = designs.paper_prototype()
    force = analyze_statics(design).blocked_force
    result = fit_statics(design, [StaticMeasurement("blocked_force", 0.5 * force,
                                                    0.05 * force)], ["layer1.blocked_force"])
    value = result.values[0]
    assert result.after[0] == pytest.approx(0.5 * force, rel=1e-9)

    def force_at(p: float) -> float:
        return analyze_statics(designs.load("paper_prototype", [f"layer1.blocked_force={p} N"]
                                                       )).blocked_force

    h = 1e-4
    slope = (math.log(force_at(value * (1 + h))) - math.log(force_at(value * (1 - h)))) / (
        math.log(1 + h) - math.log(1 - h))
    half = 1.96 * 0.1 / slope
    lo, hi = result.ci95[0]
    assert lo == pytest.approx(value * math.exp(-half), rel=1e-4)
    assert hi == pytest.approx(value * math.exp(half), rel=1e-4)


def test_the_2010_prototype():
    """The journal version of the prototype measures 2.5 mm and 1.7 N; the file's lossless
    first layer predicts 9.5 N. The fit says what the first layer must be instead."""
    result = fit_statics(designs.paper_prototype(),
                         [StaticMeasurement("stroke", 2.5e-3, 0.05e-3),
                          StaticMeasurement("blocked_force", 1.7, 0.1)], FIRST_LAYER)
    assert result.before[1] == pytest.approx(9.52, rel=1e-2)
    assert result.after == pytest.approx((2.5e-3, 1.7), rel=1e-9)
    assert 5 < result.values[0] < 30 and 60e-6 < result.values[1] < 120e-6


@pytest.mark.parametrize(("measurements", "parameters", "error", "message"), [
    ([], ["layer1.blocked_force"], DesignError, "1 values from 0 measurement(s)"),
    ([("stroke", 2e-3, 1e-4)], [], DesignError, "give at least one value to fit"),
    ([("stroke", 2e-3, 1e-4), ("stroke", 2e-3, 1e-4)], ["layer1.blocked_force"], DesignError,
     "a quantity is measured twice"),
    ([("stroke", 2e-3, 1e-4), ("blocked_force", 1.7, 0.1)],
     ["layer1.blocked_force", "stack.blocked_force"], ModelError,
     "cannot be told apart"),  # a lumped first layer hides the stack
])
def test_refusals(measurements, parameters, error, message):
    with pytest.raises(error, match=message.replace("(", r"\(").replace(")", r"\)")):
        fit_statics(designs.paper_prototype(),
                    [StaticMeasurement(*m) for m in measurements], parameters)


@pytest.mark.parametrize(("args", "message"), [
    (("speed", 1.0, 0.1), "expected one of stroke, blocked_force, stiffness"),
    (("stroke", -1.0, 0.1), "expected a positive, finite measurement"),
    (("stroke", 1.0, 2.0), "expected a positive value below the measurement"),
    (("stroke", 1.0, math.nan), "expected a positive value below the measurement"),
])
def test_bad_measurements(args, message):
    with pytest.raises(DesignError, match=message):
        StaticMeasurement(*args)


def test_cli_fit_statics_writes_the_fitted_design(cli, tmp_path):
    out = tmp_path / "fitted.toml"
    run = cli("fit-statics", "--stroke", "2.5 mm ± 0.05 mm", "--blocked-force", "1.7 N ± 6 %",
              "-o", str(out), "--json")
    assert run.code == 0, run.stderr
    import json

    data = json.loads(run.stdout)
    assert data["measurements"]["blocked_force"]["sigma"] == pytest.approx(0.102, rel=1e-12)
    assert data["measurements"]["stroke"]["after"] == pytest.approx(2.5e-3, rel=1e-9)
    from cellact.design.file import load_design

    fitted = load_design(out)
    assert fitted.layers[0].blocked_force == pytest.approx(
        data["fitted"]["layer1.blocked_force"]["value"], rel=1e-5)
    again = cli("fit-statics", "--stroke", "2.5 mm", "-o", str(out), "--fit",
                "layer1.blocked_force")
    assert again.code == 2 and "exists" in again.stderr


@pytest.mark.parametrize(("args", "message"), [
    ((), "give at least one of --stroke, --blocked-force, --stiffness"),
    (("--stroke", "2.5"), "the unit is missing"),
    (("--stroke", "2.5 mm ± 5 mm"), "expected a positive value below the measurement"),
    (("--stroke", "2.5 mm", "--voltage", "400 V"), "--voltage"),
    (("--stroke", "2.5 mm", "--fit", "layer9.k_x"), "layer9"),
])
def test_cli_fit_statics_refusals(refused, args, message):
    refused(("fit-statics", *args), message)
