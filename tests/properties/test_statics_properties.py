"""Physical invariants of the statics, as hypothesis properties."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cellact import designs
from cellact.design import dumps_design, loads_design
from cellact.statics.performance import analyze_statics, stroke_curve

PROTOTYPE = designs.paper_prototype()
THREE = designs.three_layer()
angles = st.floats(min_value=math.radians(2), max_value=math.radians(60))


def _with_layer(design, index, **changes):
    layers = list(design.layers)
    layers[index] = dataclasses.replace(layers[index], **changes)
    return dataclasses.replace(design, layers=tuple(layers))


@given(a=angles, b=angles)
def test_gain_falls_as_theta0_rises(a, b):
    lo, hi = sorted((a, b))
    if hi - lo < 1e-9:
        return
    g = [_with_layer(PROTOTYPE, 1, theta0=t).layers[1].strain_gain for t in (lo, hi)]
    assert g[0] > g[1]


@settings(max_examples=40, deadline=None)
@given(t1=angles, t2=angles, t3=angles, n2=st.integers(1, 8), n3=st.integers(1, 8))
def test_layers_compose_as_a_product(t1, t2, t3, n2, n3):
    design = _with_layer(THREE, 0, theta0=t1)
    design = _with_layer(design, 1, theta0=t2, units_in_series=n2)
    design = _with_layer(design, 2, theta0=t3, units_in_series=n3)
    r = analyze_statics(design)
    gains = [layer.strain_gain for layer in design.layers]
    assert math.isclose(r.gain_product, math.prod(gains), rel_tol=1e-12)
    expected = design.stack.free_displacement
    for layer in design.layers:
        expected *= layer.units_in_series / math.tan(layer.theta0)
    assert math.isclose(r.free_displacement.ideal, expected, rel_tol=1e-12)


@settings(max_examples=25, deadline=None)
@given(theta0=st.floats(min_value=math.radians(4), max_value=math.radians(40)),
       motion=st.sampled_from(["contracts", "extends"]))
def test_stroke_is_monotone_in_voltage(theta0, motion):
    design = _with_layer(_with_layer(PROTOTYPE, 1, theta0=theta0), 0, output_motion=motion)
    curve = stroke_curve(design, np.linspace(0.0, 150.0, 16))
    for key in ("ideal", "kinematic", "compliant", "compliant_linear"):
        assert np.all(np.diff(curve[key]) >= -1e-15), key


@settings(max_examples=25, deadline=None)
@given(theta0=st.floats(min_value=1e-3, max_value=1.5), k_x=st.floats(1.0, 1e9),
       mass=st.floats(1e-6, 1.0), units=st.integers(1, 10_000))
def test_round_trip_of_any_valid_design(theta0, k_x, mass, units):
    design = _with_layer(PROTOTYPE, 1, theta0=theta0, k_x=k_x, oblique_link_mass=mass)
    design = dataclasses.replace(design, chain=dataclasses.replace(design.chain, units=units))
    assert loads_design(dumps_design(design)) == design


@settings(max_examples=25, deadline=None)
@given(theta0=angles)
def test_compliance_only_takes_stroke_away(theta0):
    r = analyze_statics(_with_layer(PROTOTYPE, 1, theta0=theta0))
    fd = r.free_displacement
    assert fd.compliant <= fd.kinematic * (1 + 1e-12)
    assert fd.compliant_linear <= fd.ideal * (1 + 1e-12)
