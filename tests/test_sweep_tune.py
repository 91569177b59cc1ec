"""Parameter studies and inverse tuning."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cellact import designs
from cellact.analysis.modes import analyze_modes
from cellact.analysis.sweep import parse_axis, sweep
from cellact.analysis.tune import Target, parse_target, tune
from cellact.design import load_design
from cellact.design.paths import field_at, with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import DesignError, ModelError

WING = designs.flapping_wing()


def _first_mode(design):
    return analyze_modes(linearize(design)).natural_frequencies_hz[0]


def test_sweep_equals_point_by_point():
    axis = parse_axis(WING, "layer2.flexure.thickness=0.05 mm..0.2 mm:5")
    ds = sweep(WING, [axis], modes=3)
    assert ds["layer2.flexure.thickness"].attrs["units"] == "m"
    for t, f in zip(axis.values, ds["natural_frequency"].values, strict=True):
        d = with_values(WING, {"layer2.flexure.thickness": t})
        assert f == pytest.approx(analyze_modes(linearize(d)).natural_frequencies_hz[:3],
                                  rel=1e-9)


def test_two_dimensional_sweep_and_netcdf(tmp_path):
    axes = [parse_axis(WING, "load.wing_mass=0.2 g..1 g:4:log"),
            parse_axis(WING, "layer2.k_y=3 N/mm..6 N/mm:3")]
    ds = sweep(WING, axes, modes=2)
    assert ds["natural_frequency"].shape == (4, 3, 2)
    assert ds["load.wing_mass"].values == pytest.approx(np.geomspace(0.2e-3, 1e-3, 4))
    ds.to_netcdf(tmp_path / "s.nc", engine="scipy")
    back = xr.open_dataset(tmp_path / "s.nc", engine="scipy")
    assert back["natural_frequency"].attrs["units"] == "Hz"
    back.close()
    # heavier wing, lower first mode (monotone along that axis)
    assert np.all(np.diff(ds["natural_frequency"].sel(mode=1).values, axis=0) < 0)


def test_chain_length_sweep_has_varying_size():
    ds = sweep(designs.paper_prototype(), [parse_axis(designs.paper_prototype(),
                                                      "chain.units=1..4:4")], modes=2)
    assert ds["chain.units"].values.tolist() == [1, 2, 3, 4]
    assert np.all(np.diff(ds["natural_frequency"].sel(mode=1).values) < 0)


def test_tuning_finds_a_known_solution():
    known = with_values(WING, {"load.wing_mass": 0.9e-3})
    target = Target(1, _first_mode(known))
    result = tune(WING, [target], ["load.wing_mass"])
    assert result.values[0] == pytest.approx(0.9e-3, rel=1e-6)
    assert result.achieved_hz[0] == pytest.approx(target.frequency_hz, rel=1e-9)
    assert result.sensitivity[0][0] < 0  # a heavier wing lowers the mode


def test_tuning_two_targets_two_values():
    known = with_values(WING, {"load.wing_stiffness": 15.0, "layer2.flexure.thickness": 0.12e-3})
    f = analyze_modes(linearize(known)).natural_frequencies_hz
    result = tune(WING, [Target(1, f[0]), Target(2, f[1])],
                  ["load.wing_stiffness", "layer2.flexure.thickness"])
    assert result.values == pytest.approx((15.0, 0.12e-3), rel=1e-5)


def test_impossible_target_says_so():
    with pytest.raises(ModelError, match="cannot reach mode1 = 1000 Hz by varying "
                                         "load.coupling_mass within their bounds; the closest"):
        tune(WING, [parse_target("mode1=1000 Hz")], ["load.coupling_mass"])


def test_tuning_respects_the_yield_limit():
    """Thick flexures bend to a high stress at full stroke: a target that needs them is
    refused rather than met."""
    d = designs.load("paper_prototype", ["layer2.flexure.yield_strength=160 MPa"])
    with pytest.raises(ModelError):
        tune(d, [Target(1, 80.0)], ["layer2.flexure.thickness"])


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: parse_target("first=30 Hz"), "expected modeK=FREQUENCY"),
        (lambda: parse_target("mode1=30 N"), "expected a frequency"),
        (lambda: parse_axis(WING, "layer2.flexure.thickness=0.05..0.2"), "START..STOP:N"),
        (lambda: parse_axis(WING, "layer2.flexure.thickness=0.05 mm..0.2 mm:1"),
         "at least 2"),
        (lambda: parse_axis(WING, "layer2.flexure.thickness=0.05 N..0.2 N:5"),
         "expected a length"),
        (lambda: field_at(WING, "layer9.theta0"), "the design has no layer9"),
        (lambda: field_at(designs.paper_prototype(), "load.wing_mass"),
         "the design has no [load] table"),
        (lambda: tune(WING, [Target(9, 30.0)], ["load.wing_mass"]),
         "mode9: the design has only 3 modes"),
        (lambda: tune(WING, [Target(1, 30.0)], ["layer2.kind"]), "not a value of the design"),
    ],
)
def test_bad_sweep_and_tune_requests(call, message):
    with pytest.raises((DesignError, ModelError), match=message.replace("[", r"\[")
                       .replace("]", r"\]")):
        call()


def test_cli_sweep_and_tune(cli, tmp_path):
    nc, fig, tuned = tmp_path / "s.nc", tmp_path / "s.png", tmp_path / "tuned.toml"
    run = cli("sweep", "flapping_wing", "--vary", "load.wing_mass=0.2 g..1 g:5",
              "-o", str(nc), "--figure", str(fig))
    assert run.code == 0, run.stderr
    assert nc.exists() and fig.read_bytes()[:4] == b"\x89PNG"
    run = cli("tune", "flapping_wing", "--target", "mode1=30 Hz", "--free", "load.wing_mass",
              "--bounds", "load.wing_mass=0.1 g..1 g", "-o", str(tuned), "--json")
    assert run.code == 0, run.stderr
    import json

    data = json.loads(run.stdout)
    assert data["targets"][0]["achieved_hz"] == pytest.approx(30.0, rel=1e-6)
    assert _first_mode(load_design(tuned)) == pytest.approx(30.0, rel=1e-6)
    again = cli("tune", "flapping_wing", "--target", "mode1=30 Hz", "--free",
                "load.wing_mass", "-o", str(tuned))
    assert again.code == 2 and "exists already" in again.stderr
    bad = cli("sweep", "--vary", "layer2.theta0=1 deg..5 deg:3", "-o", str(tmp_path / "x.csv"))
    assert bad.code == 2 and "expected a .nc (NetCDF) or .zarr (Zarr) file name" in bad.stderr
