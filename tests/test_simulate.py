"""Time simulation of the nonlinear model."""

from __future__ import annotations

import numpy as np
import pytest

from cellact import designs
from cellact.analysis.signals import EXPERIMENT_CHIRP, chirp, sampled, sine, step
from cellact.analysis.simulate import energy, simulate
from cellact.dynamics.formulations import chain_model
from cellact.errors import ModelError


def test_undamped_run_conserves_energy():
    """An undamped free vibration keeps T + V to 1e-6 relative over 1 s."""
    design = designs.load("paper_prototype", ["damping.model=none"])
    model = chain_model(design)
    x0 = np.zeros(4)
    x0[0] = 2e-4  # 0.2 mm at the top: large enough for the trigonometry to matter
    x0[1] = 1e-5
    sim = simulate(design, step(0.0), 1.0, 2000, linear=False, initial_state=x0, rtol=1e-11)
    e = np.array([energy(model, x) for x in sim.states[::20]])
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-6


def test_chain_conserves_energy():
    design = designs.load("paper_prototype", ["damping.model=none", "chain.units=3"])
    model = chain_model(design)
    x0 = np.zeros(12)
    x0[[0, 2, 4]] = [1e-4, -5e-5, 2e-4]
    sim = simulate(design, step(0.0), 0.2, 2000, linear=False, initial_state=x0, rtol=1e-11)
    e = np.array([energy(model, x) for x in sim.states[::20]])
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-6


@pytest.mark.parametrize("signal", [sine(0.05, 30.0), step(0.05)], ids=["sine", "step"])
def test_small_amplitude_nonlinear_equals_linear(signal):
    design = designs.load("paper_prototype", ["damping.ratio=0.05"])
    sim = simulate(design, signal, 0.5, 4000, rtol=1e-9)
    nl, li = sim.nonlinear["output"], sim.linear["output"]
    assert np.max(np.abs(nl - li)) <= 0.005 * np.max(np.abs(li))


def test_large_step_settles_on_the_nonlinear_equilibrium():
    """A 150 V step settles where the exact statics of the model put it (brentq on the
    potential), not where the linear model does."""
    import math

    design = designs.load("paper_prototype", ["damping.ratio=0.2"])
    model = chain_model(design)
    sim = simulate(design, step(150.0), 0.4, 2000, rtol=1e-9)
    f0 = model.p.drive_sign * model.p.force_per_volt * 150.0
    phi = model.equilibrium(f0)[0]
    exact = 2 * model.p.l1 * (math.sin(model.p.theta0 + phi) - math.sin(model.p.theta0))
    final_nl, final_li = sim.nonlinear["output"][-1], sim.linear["output"][-1]
    assert final_nl == pytest.approx(exact, rel=1e-4)
    assert abs(final_li - exact) > 20 * abs(final_nl - exact)


def test_experiment_chirp_signal():
    s = chirp(1.0, **EXPERIMENT_CHIRP)
    t = np.linspace(0, 1, 200001)
    v = s.voltage(t)
    assert v[0] == pytest.approx(0.0, abs=1e-12)
    assert v.min() >= -1e-12 and v.max() <= 50 + 1e-12 and v.max() > 49.9
    assert s.max_frequency == 500.0


def test_outputs_and_dataset(tmp_path):
    design = designs.load("paper_prototype", ["chain.units=2"])
    sim = simulate(design, sine(5.0, 20.0), 0.1, 2000,
                   outputs=("output", "phi_1", "y_p2", "stroke_2"))
    assert set(sim.nonlinear) == {"output", "phi_1", "y_p2", "stroke_2"}
    ds = sim.to_dataset()
    assert ds["output_nonlinear"].attrs["units"] == "m"
    assert ds["phi_1_linear"].attrs["units"] == "rad"
    ds.to_netcdf(tmp_path / "x.nc", engine="scipy")
    assert len(sim.time) == 201


def test_sampled_signal_and_errors():
    s = sampled(np.array([0.0, 1.0]), np.array([0.0, 10.0]))
    assert s.voltage(np.array([0.5]))[0] == pytest.approx(5.0)
    with pytest.raises(ModelError, match="must increase strictly"):
        sampled(np.array([0.0, 0.0, 1.0]), np.zeros(3))
    with pytest.raises(ModelError, match="NaN or infinite"):
        sampled(np.array([0.0, 1.0]), np.array([0.0, np.nan]))
    with pytest.raises(ModelError, match="output 'phi_9'"):
        simulate(designs.paper_prototype(), step(1.0), 0.01, 1000, outputs=("phi_9",))


def test_snap_through_is_reported():
    design = designs.load("paper_prototype", ["damping.ratio=0.002"])
    sim = simulate(design, chirp(0.3, 30.0, 60.0, 0.0, 50.0), 0.3, 2000, linear=False)
    assert any("passed flat" in w for w in sim.warnings)
