"""The batched engine: a batch equals its designs one at a time, however it is cut.

Random valid designs (hypothesis) evaluated as one batch must equal each design evaluated
alone — the batch of one, the path ``analyze_statics`` takes — to 1e-12 relative, and the
frequencies must equal those of the general linear model (``linearize`` + ``analyze_modes``:
junction matrices and a dense or closed-form eigen-solution per design).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cellact import designs
from cellact.analysis.design_space import evaluate
from cellact.analysis.modes import analyze_modes
from cellact.design.batch import DesignBatch
from cellact.design.paths import with_values
from cellact.dynamics.batched import natural_frequencies
from cellact.dynamics.formulations import linearize
from cellact.statics.performance import analyze_statics, statics

BASES = {"paper_prototype": designs.paper_prototype(), "flapping_wing": designs.flapping_wing(),
         "three_layer": designs.three_layer()}

# A value drawn for each key: (key, low, high), SI, log-uniform.
KEYS = {
    "paper_prototype": [("layer2.theta0", math.radians(3), math.radians(30)),
                        ("layer2.k_x", 2e3, 6e4), ("layer2.k_y", 1e3, 3e4),
                        ("layer2.flexure.thickness", 0.05e-3, 0.3e-3),
                        ("layer1.free_displacement", 40e-6, 120e-6)],
    "flapping_wing": [("layer2.theta0", math.radians(4), math.radians(20)),
                      ("load.wing_mass", 0.1e-3, 2e-3), ("load.wing_stiffness", 5.0, 50.0),
                      ("layer2.k_x", 4e3, 4e4)],
    "three_layer": [("layer1.theta0", math.radians(4), math.radians(25)),
                    ("layer3.theta0", math.radians(15), math.radians(45)),
                    ("layer3.k_x", 5e3, 2e5)],
}


SMALL = st.integers(1, 6)


@st.composite
def batches(draw, size=SMALL):
    base = draw(st.sampled_from(sorted(BASES)))
    n = draw(size)
    fractions = st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n)
    values = {key: np.exp(np.log(lo) + np.array(draw(fractions)) * (np.log(hi) - np.log(lo)))
              for key, lo, hi in KEYS[base]}
    return base, values


def _one(base, values, i):
    return with_values(BASES[base], {k: float(v[i]) for k, v in values.items()})


def _at(value, i):
    value = np.asarray(value)
    return float(value if value.ndim == 0 else value[i])


def _close(a, b, rtol):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.array_equal(np.isnan(a), np.isnan(b)) and np.allclose(
        a[~np.isnan(a)], b[~np.isnan(b)], rtol=rtol, atol=0)


@settings(max_examples=15, deadline=None)
@given(batches())
def test_batched_statics_equal_each_design_alone(case):
    base, values = case
    together = statics(DesignBatch(BASES[base], values))
    for i in range(len(next(iter(values.values())))):
        alone = analyze_statics(_one(base, values, i))
        for got, want in ((together.free_displacement.compliant,
                           alone.free_displacement.compliant),
                          (together.free_displacement.kinematic,
                           alone.free_displacement.kinematic),
                          (together.blocked_force, alone.blocked_force),
                          (together.stiffness, alone.stiffness),
                          (together.layers[-1].rotation, alone.layers[-1].rotation),
                          (together.layers[-1].hinge_stress["apex"],
                           alone.layers[-1].hinge_stress["apex"])):
            assert math.isclose(_at(got, i), want, rel_tol=1e-12)


@settings(max_examples=15, deadline=None)
@given(batches())
def test_batched_frequencies_equal_the_linear_model(case):
    base, values = case
    together = natural_frequencies(DesignBatch(BASES[base], values), 3)
    for i in range(together.shape[0]):
        model = linearize(_one(base, values, i))
        want = analyze_modes(model, lowest=min(3, model.ndof)).natural_frequencies_hz
        assert _close(together[i, :len(want)], want, 1e-12)


@settings(max_examples=15, deadline=None)
@given(batches(size=st.integers(2, 40)), st.integers(1, 9))
def test_results_do_not_depend_on_the_block_size(case, block):
    base, values = case
    whole = evaluate(BASES[base], values)
    cut = evaluate(BASES[base], values, block=block)
    for name in whole:
        assert np.array_equal(whole[name], cut[name], equal_nan=name != "status"), name


def test_invalid_points_are_masked_with_a_reason():
    values = {"layer2.theta0": np.radians([8.0, 95.0, 8.0, 8.0]),
              "layer2.flexure.thickness": np.array([0.1e-3, 0.1e-3, 4e-3, 0.1e-3]),
              "layer1.free_displacement": np.array([80e-6, 80e-6, 80e-6, 5e-3])}
    out = evaluate(BASES["paper_prototype"], values)
    from cellact.analysis.design_space import describe_status

    reasons = [describe_status(s) for s in out["status"]]
    assert reasons[:3] == [[], ["invalid_value"], ["invalid_geometry"]]
    # six units of 5 mm open the rhombus past square (25.5 mm), and bend it past yield
    assert reasons[3] == ["goes_square", "over_yield"]
    assert np.isnan(out["natural_frequency"][1:3]).all()
    assert np.isfinite(out["free_displacement"][[0, 3]]).all()
