"""The batched engine against the scalar code it replaced (``tests/data/scalar_reference.json``).

The reference holds 180 random designs (prototype-like, three-layer and flapping-wing, with
up to ten values changed each, random voltages and chain lengths), their statics and their
lowest natural frequencies and zeros, as the per-design scalar code computed them at commit
3d070a6 (``tests/data/make_scalar_reference.py``, with its root solver's tolerance at
machine precision). Here each family is evaluated as one batch and must agree to 1e-12
relative, but for the statics of the three-layer family: there a stack of 80 N/µm drives
hinges some 10⁴ times softer, so the equilibrium's residual (Δx - δ_in) is a difference of
nearly equal numbers and an ulp in it moves the root by ~10⁴ ulp; the scalar code itself
moved by 2.5e-12 when only its root tolerance changed. That family is held to 5e-12.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cellact import designs
from cellact.design.batch import DesignBatch
from cellact.design.paths import field_at
from cellact.dynamics.batched import natural_frequencies, output_zeros
from cellact.statics.performance import statics

REFERENCE = json.loads((Path(__file__).parent / "data" / "scalar_reference.json").read_text())
FAMILIES = sorted({r["base"] for r in REFERENCE["designs"]})
RTOL = {"flapping_wing": 1e-12, "paper_prototype": 1e-12, "three_layer": 5e-12}


def family(base: str) -> tuple[DesignBatch, np.ndarray, list[dict]]:
    """One batch of every reference design of a family, and their voltages and records."""
    rows = [r for r in REFERENCE["designs"] if r["base"] == base]
    keys = [o.split("=", 1)[0] for o in rows[0]["overrides"]]
    values = {k: [] for k in keys}
    for r in rows:
        d = designs.load(base, r["overrides"])
        for k in keys:
            values[k].append(field_at(d, k)[0])
    batch = DesignBatch(designs.load(base), {k: np.array(v) for k, v in values.items()})
    return batch, np.array([r["voltage"] for r in rows]), rows


@pytest.mark.parametrize("base", FAMILIES)
def test_statics_equal_the_scalar_code(base):
    batch, volts, rows = family(base)
    got = statics(batch, volts)
    flags = got.problems()
    names = {"free_ideal": got.free_displacement.ideal,
             "free_kinematic": got.free_displacement.kinematic,
             "free_compliant": got.free_displacement.compliant,
             "free_compliant_linear": got.free_displacement.compliant_linear,
             "blocked_force": got.blocked_force, "stiffness": got.stiffness,
             "rotation": got.layers[-1].rotation,
             "hinge_stress": np.maximum(*got.layers[-1].hinge_stress.values()),
             "energy_density": got.energy_density, "specific_energy": got.specific_energy,
             "mass": got.mass}
    for name, values in names.items():
        want = np.array([r["statics"][name] for r in rows])
        np.testing.assert_allclose(np.broadcast_to(values, want.shape), want, rtol=RTOL[base],
                                   atol=0, err_msg=name)
    for flag, name in (("goes_flat", "goes_flat"), ("goes_square", "goes_square"),
                       ("over_yield", "over_yield")):
        want = np.array([r["statics"][name] for r in rows])
        assert np.array_equal(np.broadcast_to(flags[flag], want.shape), want), flag


@pytest.mark.parametrize("base", FAMILIES)
def test_frequencies_and_zeros_equal_the_scalar_code(base):
    batch, _, rows = family(base)
    freqs = natural_frequencies(batch, 4)  # (B, 4), NaN past the last mode
    zeros = output_zeros(batch, 2)
    for k, r in enumerate(rows):
        want = np.array(r["natural_frequencies_hz"])
        np.testing.assert_allclose(freqs[k, :len(want)], want, rtol=1e-12, atol=0)
        assert np.all(np.isnan(freqs[k, len(want):]))
        want_z = np.array(r["zeros_hz"])
        np.testing.assert_allclose(zeros[k, :len(want_z)], want_z, rtol=1e-9, atol=0)
