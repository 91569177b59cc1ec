"""Modes (dense and sparse), zeros, and frequency responses."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg as sl

from cellact import designs
from cellact.analysis import frequency as freq_mod
from cellact.analysis.frequency import frequency_response, log_grid
from cellact.analysis.modes import analyze_modes, natural_modes, transmission_zeros
from cellact.dynamics.formulations import linearize
from cellact.errors import ModelError


@pytest.fixture(scope="module")
def chain200():
    return linearize(designs.load("paper_prototype", ["chain.units=200", "damping.model=none"]))


@pytest.fixture(scope="module")
def general200(chain200):
    """The same model without its uniform-cell shortcut: the general solvers."""
    return dataclasses.replace(chain200, cell=None)


@pytest.mark.parametrize("bias", [0.0, 40.0])
@pytest.mark.parametrize("n", [1, 3, 200])
def test_closed_form_equals_dense_generalized_eigh(n, bias):
    model = linearize(designs.load("paper_prototype", [f"chain.units={n}"]), bias_voltage=bias)
    assert model.cell is not None
    m, _, k = model.dense()
    reference = sl.eigh(k, m, eigvals_only=True)
    w2, z = natural_modes(model)
    assert w2 == pytest.approx(reference, rel=1e-8)
    assert np.allclose(z.T @ m @ z, np.eye(len(w2)), atol=1e-8)  # mass-normalised
    assert np.max(np.abs(k @ z - m @ z * w2)) < 1e-9 * np.max(np.abs(k @ z))


def test_general_dense_path_equals_closed_form(chain200, general200):
    w_closed, _ = natural_modes(chain200)
    w_dense, z = natural_modes(general200)
    assert w_dense == pytest.approx(w_closed, rel=1e-8)


def test_lowest_modes_sparse_equal_dense(general200):
    chain200 = general200
    w_all, _ = natural_modes(chain200)
    w_low, z_low = natural_modes(chain200, lowest=12)
    assert w_low == pytest.approx(w_all[:12], rel=1e-9)
    m, _, k = chain200.dense()
    residual = k @ z_low - m @ z_low * w_low
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(k @ z_low))


def test_lowest_zeros_sparse_equal_dense(chain200):  # zeros never use the cell shortcut
    dense = transmission_zeros(chain200)
    import cellact.analysis.modes as modes_mod

    limit = modes_mod.DENSE_LIMIT
    modes_mod.DENSE_LIMIT = 10
    try:
        sparse = transmission_zeros(chain200, lowest=6)
    finally:
        modes_mod.DENSE_LIMIT = limit
    assert sparse == pytest.approx(dense[:len(sparse)], rel=1e-7)
    assert len(sparse) >= 4


def test_mode_descriptions_match_the_paper(prototype):
    """Sec. IV-B: the fundamental moves the piezo unit and the rhombus in phase, the second
    in opposing phase."""
    r = analyze_modes(linearize(prototype))
    assert "in phase" in r.modes[0].description
    assert "opposing phase" in r.modes[1].description
    assert all(m.effective_mass > 0 for m in r.modes)


def test_frequency_response_equals_state_space(prototype):
    model = linearize(prototype)
    f = log_grid(1.0, 500.0, 50)
    fr = frequency_response(model, f)
    ss = model.state_space()
    direct = [(ss.C @ np.linalg.solve(2j * math.pi * x * np.eye(4) - ss.A, ss.B))[0, 0]
              for x in f]
    assert fr.response.shape == (1, 50)
    assert fr.response[0] == pytest.approx(np.array(direct), rel=1e-9)
    assert fr.unit == "m/V"
    assert fr.resonances_hz[0] == pytest.approx([40.994, 291.62], rel=1e-4)
    assert fr.antiresonances_hz[0] == pytest.approx([134.73], rel=1e-4)


def test_batch_of_designs_is_vectorized(prototype):
    models = [linearize(designs.load("paper_prototype", [f"layer2.k_y={k} N/mm"]))
              for k in (3, 4.3, 6)]
    f = log_grid(10, 400, 30)
    batch = frequency_response(models, f, markers=False)
    assert batch.response.shape == (3, 30)
    for i, m in enumerate(models):
        assert batch.response[i] == pytest.approx(frequency_response(m, f).response[0])


def test_sparse_path_equals_batched_path(monkeypatch):
    model = linearize(designs.load("paper_prototype", ["chain.units=5"]))
    f = log_grid(1, 400, 40)
    batched = frequency_response(model, f, markers=False).response
    monkeypatch.setattr(freq_mod, "BATCHED_LIMIT", 0)
    sparse = frequency_response(model, f, markers=False).response
    assert sparse == pytest.approx(batched, rel=1e-9)


def test_other_outputs_and_inputs(prototype):
    model = linearize(prototype)
    f = np.array([0.01])  # quasi-static
    out = frequency_response(model, f, "force", "output", markers=False).response[0, 0]
    stroke = frequency_response(model, f, "force", "stroke_1", markers=False).response[0, 0]
    phi = frequency_response(model, f, "force", "phi_1", markers=False).response[0, 0]
    assert stroke == pytest.approx(out, rel=1e-12)
    assert out == pytest.approx(2 * 12.9e-3 * math.cos(math.radians(8)) * phi, rel=1e-9)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda m: m.output_vector("phi_3"), "unit 3 does not exist; the chain has 1 unit"),
        (lambda m: m.output_vector("speed"), "output 'speed': expected output, phi_I"),
        (lambda m: m.input_vector("current"), "input 'current': expected one of voltage, force"),
        (lambda m: log_grid(10, 1, 5), "expected 0 < fmin < fmax"),
        (lambda m: natural_modes(m, lowest=0), "--lowest 0: expected a positive whole number"),
    ],
)
def test_bad_requests(prototype, call, message):
    with pytest.raises(ModelError, match=message):
        call(linearize(prototype))
