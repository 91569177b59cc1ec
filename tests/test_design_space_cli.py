"""Sweeps and tolerance samples through the command line: serial and on a real LocalCluster.

The ``--workers 2`` runs start a real ``dask.distributed`` LocalCluster of two worker
processes (the CLI's own path); their files must equal the serial run's byte for byte
(NetCDF) or array for array (Zarr).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from cellact import designs
from cellact.analysis.modes import analyze_modes
from cellact.design.paths import with_values
from cellact.dynamics.formulations import linearize

GRID = ["--vary", "layer2.theta0=5 deg..12 deg:40", "--vary", "layer2.k_x=5 N/mm..50 N/mm:30",
        "--chunk-size", "250"]


def test_sweep_on_two_workers_writes_the_same_file(cli, tmp_path):
    serial, parallel = tmp_path / "serial.nc", tmp_path / "parallel.nc"
    one = cli("sweep", *GRID, "-o", str(serial))
    assert one.code == 0, one.stderr
    two = cli("sweep", *GRID, "-o", str(parallel), "--workers", "2")
    assert two.code == 0, two.stderr
    assert serial.read_bytes() == parallel.read_bytes()
    with xr.open_dataset(serial, engine="scipy") as ds:
        assert ds["natural_frequency"].shape == (40, 30, 4)
        # one point against the design file path (linearize + modes of that design)
        theta, k_x = float(ds["layer2.theta0"][7]), float(ds["layer2.k_x"][11])
        d = with_values(designs.paper_prototype(), {"layer2.theta0": theta,
                                                    "layer2.k_x": k_x})
        want = analyze_modes(linearize(d)).natural_frequencies_hz
        np.testing.assert_allclose(ds["natural_frequency"].values[7, 11, :2], want,
                                   rtol=1e-12)
        assert ds["status"].attrs["flag_meanings"].split()[0] == "invalid_value"


def test_sweep_on_an_existing_scheduler(cli, tmp_path):
    """--scheduler ADDRESS: the user's own cluster (here a LocalCluster started by the test),
    the same code path as --workers, the same file."""
    from distributed import Client

    from cellact.backends.run import local_cluster

    serial, remote = tmp_path / "serial.nc", tmp_path / "remote.nc"
    assert cli("sweep", *GRID, "-o", str(serial)).code == 0
    with local_cluster(2) as cluster, Client(cluster) as client:
        run = cli("sweep", *GRID, "-o", str(remote), "--scheduler", cluster.scheduler_address)
        assert run.code == 0, run.stderr
        assert len(client.scheduler_info()["workers"]) == 2
    assert serial.read_bytes() == remote.read_bytes()


def test_zarr_serial_and_two_workers_agree(cli, tmp_path):
    grid = ["--vary", "layer2.theta0=2 deg..40 deg:60", "--vary",
            "layer2.flexure.thickness=0.05 mm..0.4 mm:50", "--vary", "chain.units=1..3:3",
            "--chunk-size", "1000"]
    a, b = tmp_path / "a.zarr", tmp_path / "b.zarr"
    assert cli("sweep", *grid, "-o", str(a)).code == 0
    run = cli("sweep", *grid, "-o", str(b), "--workers", "2", "--json")
    assert run.code == 0, run.stderr
    summary = json.loads(run.stdout)
    assert summary["points"] == 60 * 50 * 3
    # past θ0 = asin(13 mm / 25.8 mm) = 30.26 deg the oblique links rise more than the
    # 13 mm body: flagged, not fatal
    too_tall = int(np.sum(2 * 12.9 * np.sin(np.radians(np.linspace(2, 40, 60))) > 13.0))
    assert too_tall == 16
    assert summary["reasons"]["does_not_fit"] == too_tall * 50 * 3
    assert summary["usable"] == summary["points"] - too_tall * 50 * 3
    with xr.open_zarr(a) as x, xr.open_zarr(b) as y:
        for name in x.data_vars:
            assert np.array_equal(x[name].values, y[name].values,
                                  equal_nan=x[name].dtype.kind == "f"), name
    again = cli("sweep", *grid, "-o", str(a))
    assert again.code == 2 and "exists" in again.stderr
    assert cli("sweep", *grid, "-o", str(a), "--force").code == 0


def test_sweep_of_four_axes_and_masked_points(cli, tmp_path):
    out = tmp_path / "four.nc"
    run = cli("sweep", "--vary", "layer2.theta0=-5 deg..20 deg:6",
              "--vary", "layer2.k_x=5 N/mm..50 N/mm:3", "--vary", "layer2.k_y=2 N/mm..8 N/mm:2",
              "--vary", "layer2.flexure.thickness=0.08 mm..0.12 mm:2", "-o", str(out), "--json")
    assert run.code == 0, run.stderr
    summary = json.loads(run.stdout)
    assert summary["points"] == 72
    assert summary["reasons"]["invalid_value"] == 2 * 3 * 2 * 2  # θ0 = -5 deg and 0 deg
    with xr.open_dataset(out, engine="scipy") as ds:
        assert ds["natural_frequency"].dims == ("layer2.theta0", "layer2.k_x", "layer2.k_y",
                                                "layer2.flexure.thickness", "mode")
        assert np.isnan(ds["natural_frequency"].values[:2]).all()
        assert np.isfinite(ds["natural_frequency"].values[2:, ..., :2]).all()


def test_sample_json_and_workers(cli, tmp_path):
    args = ["sample", "--vary", "layer2.flexure.thickness=0.1 mm ± 0.01 mm",
            "--vary", "layer2.theta0=8 deg ± 0.5 deg", "--vary", "layer2.k_x=12 N/mm ± 10 %",
            "--samples", "512", "--seed", "3", "--band", "mode1=39 Hz..43 Hz", "--json",
            "--chunk-size", "700"]
    one = cli(*args, "-o", str(tmp_path / "a.nc"))
    assert one.code == 0, one.stderr
    two = cli(*args, "-o", str(tmp_path / "b.nc"), "--workers", "2")
    assert two.code == 0, two.stderr
    assert (tmp_path / "a.nc").read_bytes() == (tmp_path / "b.nc").read_bytes()
    data = json.loads(one.stdout)
    assert data == json.loads(two.stdout) | {"output": data["output"]}
    assert data["samples"] == 512 * (3 + 2)
    assert set(data["percentiles"]["mode1"]) == {"5", "50", "95"}
    p5, p50, p95 = (data["percentiles"]["mode1"][k] for k in ("5", "50", "95"))
    assert p5 < p50 < p95 and p50 == pytest.approx(41.0, rel=0.01)
    s = data["sobol"]["mode1"]
    # the first mode goes with the cube of the flexure thickness: it dominates
    assert s["layer2.flexure.thickness"]["S1"] > 0.5
    assert all(0 <= s[k]["ST"] <= 1.1 for k in s)
    assert 0 < data["probabilities"]["mode1 outside 39 Hz..43 Hz"] < 0.2
    assert data["probabilities"]["over_yield"] == 0


def test_sample_percentiles_follow_the_distribution(cli):
    """A tolerance on k_y alone moves the zero ω_z = sqrt(2 k_y / m_p): its percentiles
    follow from the normal distribution of k_y (hand-worked: k_y = 4.3 N/mm ± 3 σ, σ =
    0.043 N/mm; the 95th percentile of k_y is 4.3 + 1.645 σ)."""
    from cellact.analysis.sample import parse_tolerance, sample

    d = designs.paper_prototype()
    r = sample(d, [parse_tolerance(d, "layer2.k_y=4.3 N/mm ± 3 %")], samples=4096, seed=0)
    f95 = r.percentiles["mode2"]["95"]
    sigma = 0.01 * 4300.0
    stiff = with_values(d, {"layer2.k_y": 4300.0 + 1.6449 * sigma})
    want = analyze_modes(linearize(stiff)).natural_frequencies_hz[1]
    assert f95 == pytest.approx(want, rel=2e-3)
    assert r.sobol["mode2"]["layer2.k_y"]["S1"] == pytest.approx(1.0, abs=0.05)
    assert math.isclose(r.probabilities["unusable"], 0.0)


@pytest.mark.parametrize(("args", "message"), [
    (["sample", "--vary", "layer2.k_x=12 N/mm ± 2 mm"], "expected a stiffness"),
    (["sample", "--vary", "layer2.k_x=12 N/mm ± 5 %", "--samples", "0"],
     "--samples 0: expected from 1"),
    (["sample", "--vary", "layer2.k_x=12 N/mm"], "expected KEY=NOMINAL ± TOL"),
    (["sample", "--vary", "layer2.k_x=12 N/mm ± 5 %", "--distribution", "cauchy"],
     "--distribution 'cauchy': expected one of normal, uniform"),
    (["sample", "--vary", "layer2.k_x=12 N/mm ± 5 %", "--band", "mode3=1 Hz..2 Hz"],
     "--band mode3: only the lowest 2 modes"),
    (["sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3", "--scheduler", "tcp://127.0.0.1:9"],
     "scheduler 'tcp://127.0.0.1:9': cannot connect"),
    (["sweep"] + ["--vary", "layer2.k_x=1 N/mm..2 N/mm:3"] * 2, "each key may be varied once"),
    (["sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3", "--figure", "no/such/f.png"],
     "the folder"),
    (["sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3", "--modes", "1000000000"],
     "--modes 1000000000: expected from 1 to 64"),
    (["sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3", "--workers", "2", "--scheduler",
      "tcp://127.0.0.1:1"], "give either --workers or --scheduler, not both"),
    (["sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3", "--workers", "100000"],
     "--workers 100000: expected from 1 to"),
    (["sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3", "--scheduler", "notaurl"],
     "expected a Dask scheduler address"),
    (["sweep", "--vary", "layer2.theta0=4 deg..12 deg:10000",
      "--vary", "layer2.k_x=1 N/mm..2 N/mm:10000", "--vary", "layer2.k_y=1 N/mm..2 N/mm:10000"],
     "more than the 1e+10 a run takes"),
    (["sweep", "--vary", "layer2.theta0=4 deg..12 deg:10000",
      "--vary", "layer2.k_x=1 N/mm..2 N/mm:10000", "--vary", "layer2.k_y=1 N/mm..2 N/mm:10"],
     "write it chunk by chunk with -o out.zarr"),
    (["sweep", "--vary", "chain.units=1.5..5:3"], "expected whole numbers"),
    (["sweep", "--vary", "chain.units=1..5:10"], "there are only 5 whole numbers there"),
    (["sample", "--vary", "layer2.k_x=12 N/mm ± 5 %", "--seed", "-1"],
     "--seed -1: expected a whole number of 0 or more"),
    (["sample", "--vary", "layer2.k_x=12 N/mm ± 5 %", "--modes", "5", "--band",
      "mode3=1 Hz..2 Hz"], "--band mode3: the design has only 2 modes"),
    (["sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3", "--vary", "layer2.k_y=1 N/mm..2 N/mm:3",
      "--vary", "layer2.theta0=1 deg..2 deg:3", "--vary", "layer2.oblique_link_mass=1 g..2 g:2",
      "--vary", "chain.units=1..2:2"], "expected one to 4"),
])
def test_bad_design_space_options(refused, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    refused(args, message)
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_zarr_path_that_is_not_a_result_is_refused(cli, tmp_path):
    mine = tmp_path / "mine.zarr"
    mine.mkdir()
    (mine / "notes.txt").write_text("my data")
    run = cli("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3", "-o", str(mine), "--force")
    assert run.code == 2 and "is not a cellact result" in run.stderr
    assert (mine / "notes.txt").read_text() == "my data"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.zarr"]
