"""Physical invariants of the dynamics, as hypothesis properties."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cellact import designs
from cellact.analysis.modes import analyze_modes
from cellact.dynamics.formulations import linearize

BASE = designs.load("paper_prototype", ["damping.model=none"])


def _scaled_masses(design, s):
    layer = design.layers[1]
    layer = dataclasses.replace(
        layer, oblique_link_mass=layer.oblique_link_mass * s,
        side_link_mass=layer.side_link_mass * s, output_link_mass=layer.output_link_mass * s,
        oblique_link_inertia=layer.oblique_link_inertia * s,
        suspended_mass=design.suspended_masses[1] * s)
    return dataclasses.replace(design, layers=(design.layers[0], layer))


@settings(max_examples=20, deadline=None)
@given(s=st.floats(0.05, 20.0), n=st.integers(1, 4),
       formulation=st.sampled_from(["derived", "paper"]))
def test_scaling_all_masses_scales_frequencies(s, n, formulation):
    if formulation == "paper" and n > 1:
        n = 1
    base = dataclasses.replace(BASE, chain=dataclasses.replace(BASE.chain, units=n))
    f = analyze_modes(linearize(base, formulation)).natural_frequencies_hz
    g = analyze_modes(linearize(_scaled_masses(base, s), formulation)).natural_frequencies_hz
    assert np.allclose(g, f / math.sqrt(s), rtol=1e-9)


@settings(max_examples=20, deadline=None)
@given(n=st.integers(1, 12))
def test_two_n_positive_modes(n):
    base = dataclasses.replace(BASE, chain=dataclasses.replace(BASE.chain, units=n))
    f = analyze_modes(linearize(base)).natural_frequencies_hz
    assert len(f) == 2 * n and np.all(f > 0)


@settings(max_examples=15, deadline=None)
@given(t=st.floats(0.05e-3, 0.2e-3))
def test_thicker_flexures_raise_the_first_mode(t):
    thin = designs.load("paper_prototype", [f"layer2.flexure.thickness={t!r} m"])
    thick = designs.load("paper_prototype", [f"layer2.flexure.thickness={1.2 * t!r} m"])
    f_thin = analyze_modes(linearize(thin)).natural_frequencies_hz[0]
    f_thick = analyze_modes(linearize(thick)).natural_frequencies_hz[0]
    assert f_thick > f_thin
