"""Long chains end to end: no dense O(N³) step and no O(N²) memory on the CLI path.

References are dense solves built here, independently of the code under test: the modal
damping matrix C = MΦ diag(2ζω) ΦᵀM from ``scipy.linalg.eigh`` of the dense junction
matrices, frequency responses from dense solves of K - ω²M + jωC, zeros from the dense
Rosenbrock pencil.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tracemalloc

import numpy as np
import pytest
import scipy.linalg as sl

from cellact import designs
from cellact.analysis import frequency as freq_mod
from cellact.analysis.frequency import frequency_response
from cellact.analysis.modes import (
    analyze_modes,
    collocated_index,
    natural_modes,
    transmission_zeros,
    with_modal_damping,
)
from cellact.dynamics.damping import MODAL_ALL_LIMIT, ModalDamping
from cellact.dynamics.formulations import linearize
from cellact.errors import ModelError

ZETA = 0.01


def _design(name: str = "paper_prototype", *sets: str):
    return designs.load(name, list(sets))


def _dense_modal_c(model, zeta: float = ZETA) -> np.ndarray:
    """The old dense modal damping matrix, plus the model's sparse dampers."""
    m, k = model.mass.toarray(), model.stiffness.toarray()
    w2, phi = sl.eigh(k, m)
    mphi = m @ phi
    return mphi @ np.diag(2 * zeta * np.sqrt(w2)) @ mphi.T + model.sparse_damping.toarray()


def _dense_frf(model, freqs, c_dense, input="voltage", output="output"):
    m, k = model.mass.toarray(), model.stiffness.toarray()
    b, c = model.input_vector(input), model.output_vector(output)
    return np.array([c @ np.linalg.solve(k - w**2 * m + 1j * w * c_dense, b)
                     for w in 2 * math.pi * freqs])


# ----- modes ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def chain2000():
    return linearize(_design("paper_prototype", "chain.units=2000"))


@pytest.fixture(scope="module")
def dense2000(chain2000):
    """The lowest 20 eigenvalues of the dense junction matrices (LAPACK)."""
    return sl.eigh(chain2000.stiffness.toarray(), chain2000.mass.toarray(),
                   eigvals_only=True, driver="gvd")[:20]


@pytest.mark.parametrize("path", ["closed form", "Lanczos"])
def test_lowest_20_modes_of_2000_units_equal_dense(chain2000, dense2000, path):
    model = chain2000 if path == "closed form" else dataclasses.replace(chain2000, cell=None)
    w2, z = natural_modes(model, lowest=20)
    np.testing.assert_allclose(w2, dense2000, rtol=1e-6, atol=0)
    # mass-normalised shapes that solve K z = ω² M z
    gram = z.T @ (model.mass @ z)
    np.testing.assert_allclose(gram, np.eye(20), atol=1e-8)
    residual = model.stiffness @ z - (model.mass @ z) * w2
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(model.stiffness @ z))


def test_long_modal_model_keeps_damping_low_rank(chain2000):
    """Past MODAL_ALL_LIMIT the modal term is deferred: no dense C is formed."""
    assert chain2000.ndof > MODAL_ALL_LIMIT
    modal = chain2000.modal_damping
    assert modal is not None and modal.count == 0 and not modal.complete
    with pytest.raises(ModelError, match="low-rank modal term"):
        chain2000.damping  # noqa: B018
    built = with_modal_damping(chain2000, 10.0)
    assert built.modal_damping.count >= 20
    assert built.modal_damping.shapes.shape == (chain2000.ndof, built.modal_damping.count)


def test_modal_force_equals_dense_matrix():
    model = linearize(_design("flapping_wing", "chain.units=3"))
    modal = model.modal_damping
    assert modal is not None and modal.complete
    c_dense = _dense_modal_c(model) - model.sparse_damping.toarray()
    v = np.random.default_rng(1).standard_normal((model.ndof, 2))
    np.testing.assert_allclose(modal.force(v), c_dense @ v, rtol=1e-9,
                               atol=1e-12 * np.abs(c_dense @ v).max())
    np.testing.assert_allclose(model.damping.toarray(), _dense_modal_c(model), rtol=1e-9,
                               atol=1e-12 * np.abs(c_dense).max())


# ----- frequency response --------------------------------------------------------------
SMALL = [("paper_prototype", "chain.units=3"), ("flapping_wing", "chain.units=1")]


@pytest.mark.parametrize("name,sets", SMALL, ids=["N=3", "N=1 wing"])
def test_modal_frf_of_small_chains_equals_dense_c(name, sets):
    """Every path of the response (batched dense, modal sum, banded solve with the modal
    correction by Woodbury) equals the old dense-C response to 1e-9."""
    model = linearize(_design(name, sets))
    freqs = np.geomspace(0.3, 500.0, 300)
    reference = _dense_frf(model, freqs, _dense_modal_c(model))
    omega = 2 * math.pi * freqs
    b, c = model.input_vector("voltage"), model.output_vector("output")
    modal = model.modal_damping
    partial = dataclasses.replace(model, modal_damping=dataclasses.replace(modal,
                                                                           complete=False))
    paths = {
        "public": frequency_response(model, freqs, markers=False).response[0],
        "modal sum": freq_mod._superposition(model, b, c, omega),
        "banded + Woodbury": freq_mod._banded(partial, b, c, omega),
    }
    for label, h in paths.items():
        np.testing.assert_allclose(h, reference, rtol=1e-9, atol=0, err_msg=label)


def test_modal_frf_of_a_chain_past_the_dense_limit_equals_dense_c():
    """N = 400 (800 coordinates): the closed-form modal sum damps all 2N modes."""
    model = linearize(_design("paper_prototype", "chain.units=400"))
    assert model.ndof > MODAL_ALL_LIMIT and model.modal_damping.count == 0
    freqs = np.geomspace(0.5, 400.0, 25)
    reference = _dense_frf(model, freqs, _dense_modal_c(model))
    h = frequency_response(model, freqs, markers=False).response[0]
    np.testing.assert_allclose(h, reference, rtol=1e-8, atol=0)


def test_banded_frf_of_a_long_chain_equals_dense():
    """Rayleigh damping at N = 400: one banded solve per frequency."""
    model = linearize(_design("paper_prototype", "chain.units=400", "damping.model=rayleigh",
                              "damping.alpha=3 1/s", "damping.beta=2e-5 s"))
    assert model.modal_damping is None
    freqs = np.geomspace(0.5, 400.0, 25)
    reference = _dense_frf(model, freqs, model.sparse_damping.toarray())
    h = frequency_response(model, freqs, markers=False).response[0]
    np.testing.assert_allclose(h, reference, rtol=1e-9, atol=0)


def test_truncated_modal_damping_with_a_load_is_close_to_dense_c():
    """A long chain with a load damps only its lowest modes (the rest by the load's
    dampers); within the band they cover the response equals the dense one."""
    import cellact.dynamics.damping as damping_mod

    model = linearize(_design("flapping_wing", "chain.units=350"))
    assert model.ndof > MODAL_ALL_LIMIT
    freqs = np.geomspace(0.05, 0.6, 30)
    reference = _dense_frf(model, freqs, _dense_modal_c(model))
    fr = frequency_response(model, freqs, markers=False)
    built = with_modal_damping(model, freqs[-1])
    top = built.modal_damping.omega[-1] / (2 * math.pi)
    assert top >= damping_mod.MODAL_MARGIN * freqs[-1] or \
        built.modal_damping.count == damping_mod.MODAL_MAX_MODES
    np.testing.assert_allclose(fr.response[0], reference, rtol=2e-3, atol=0)


# ----- zeros and effective masses ------------------------------------------------------
@pytest.mark.parametrize("name,sets,bias,path", [
    ("paper_prototype", ("chain.units=50",), 0.0, "closed form"),
    ("paper_prototype", ("chain.units=50",), 60.0, "closed form"),
    ("paper_prototype", ("chain.units=50",), 60.0, "Lanczos"),
    ("flapping_wing", ("chain.units=50",), 0.0, "Lanczos"),
], ids=["rest", "bias", "bias-Lanczos", "wing"])
def test_zeros_of_a_long_chain_equal_the_dense_pencil(name, sets, bias, path):
    model = linearize(_design(name, *sets), bias_voltage=bias)
    if path == "Lanczos":
        model = dataclasses.replace(model, cell=None)
    b, c = model.input_vector("voltage"), model.output_vector("output")
    assert collocated_index(b, c) == 2 * 50 - 2  # the sources act at the top only
    dense = transmission_zeros(model)  # Rosenbrock's pencil, dense
    sparse = transmission_zeros(model, lowest=12)  # the clamped top, Lanczos
    np.testing.assert_allclose(sparse, dense[:12], rtol=1e-8, atol=0)


def test_zeros_fall_back_when_not_collocated():
    """An output away from the sources: the sparse Rosenbrock pencil as before. Its
    infinite eigenvalues come out as spurious complex ones near σ = 0 and crowd some
    zeros out (a known limit of that fallback); those it returns are right."""
    model = linearize(_design("paper_prototype", "chain.units=50"))
    b, c = model.input_vector("voltage"), model.output_vector("phi_3")
    assert collocated_index(b, c) is None
    dense = transmission_zeros(model, output="phi_3")
    sparse = transmission_zeros(model, output="phi_3", lowest=6)
    assert len(sparse) >= 1
    nearest = dense[np.argmin(np.abs(dense[None, :] - sparse[:, None]), axis=1)]
    np.testing.assert_allclose(sparse, nearest, rtol=1e-6, atol=0)


@pytest.mark.parametrize("path", ["closed form", "Lanczos"])
def test_effective_masses_of_a_long_chain_equal_dense(path):
    model = linearize(_design("paper_prototype", "chain.units=50"))
    if path == "Lanczos":
        model = dataclasses.replace(model, cell=None)
    m, k = model.mass.toarray(), model.stiffness.toarray()
    w2, phi = sl.eigh(k, m)
    c = model.output_vector("output")
    expected = model.energy_factor / (c @ phi[:, :10]) ** 2
    result = analyze_modes(model, lowest=10)
    got = np.array([mode.effective_mass for mode in result.modes])
    np.testing.assert_allclose(got, expected, rtol=1e-8, atol=0)
    np.testing.assert_allclose(result.natural_frequencies_hz,
                               np.sqrt(w2[:10]) / (2 * math.pi), rtol=1e-9, atol=0)


# ----- the command line at N = 10,000 --------------------------------------------------
def test_cli_modes_of_10000_units(cli):
    r = cli("modes", "--lowest", "20", "--set", "chain.units=10000", "--json")
    assert r.code == 0, r.stderr
    data = json.loads(r.stdout)
    f = np.array(data["natural_frequencies_hz"])
    assert len(f) == 20 and np.all(np.diff(f) > 0)
    # a free-fixed string of 10,000 cells: f_k ≈ (2k - 1) f_1, f_1 ≈ 3.4 mHz
    assert f[0] == pytest.approx(3.416e-3, rel=1e-3)
    np.testing.assert_allclose(f[:5] / f[0], [1, 3, 5, 7, 9], rtol=1e-3)
    z = np.array(data["zeros_hz"])
    assert len(z) == 20 and np.all((z[:-1] > f[:19]) & (z[:-1] < f[1:]))  # interlacing


def test_cli_bode_of_10000_units(cli):
    r = cli("bode", "--set", "chain.units=10000", "--points", "200", "--json")
    assert r.code == 0, r.stderr
    data = json.loads(r.stdout)
    mag = np.array(data["magnitude"])
    assert len(mag) == 200 and np.all(np.isfinite(mag)) and np.all(mag > 0)
    # above the chain's upper band (about 304 Hz) waves die out within a few units: the
    # top responds as the top of a short chain, here the dense-C response of 100 units
    f = np.array(data["frequency_hz"])
    above = f > 350
    short = linearize(_design("paper_prototype", "chain.units=100"))
    reference = _dense_frf(short, f[above], _dense_modal_c(short))
    np.testing.assert_allclose(mag[above], np.abs(reference), rtol=1e-6, atol=0)
    assert data["resonances_hz"] == []  # the lowest 40 modes all lie below 0.3 Hz


@pytest.mark.parametrize("args", [
    ("modes", "--lowest", "20", "--set", "chain.units=10000"),
    ("bode", "--set", "chain.units=10000", "--points", "200"),
], ids=["modes", "bode"])
def test_cli_path_never_allocates_an_n_by_n_array(cli, args):
    """Peak traced memory of the whole command stays far below one dense 2N x 2N array
    (8 (2N)² bytes = 3.2 GB at N = 10,000)."""
    n = 2 * 10_000
    tracemalloc.start()
    try:
        r = cli(*args)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert r.code == 0, r.stderr
    assert peak < 8 * n * n / 20, f"peak {peak / 1e6:.0f} MB"


def test_all_shapes_of_a_long_chain_are_refused():
    model = linearize(_design("paper_prototype", "chain.units=10000", "damping.model=none"))
    with pytest.raises(ModelError, match="ask for the lowest few"):
        natural_modes(model)


def test_deferred_modal_damping_type():
    term = ModalDamping.deferred(0.02, 7)
    assert term.count == 0 and term.shapes.shape == (7, 0) and not term.complete
    np.testing.assert_array_equal(term.force(np.ones(7)), np.zeros(7))
