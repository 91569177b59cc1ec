"""The dynamics commands: modes, bode, simulate."""

from __future__ import annotations

import csv
import io
import json

import pytest
import xarray as xr


def test_modes_json(cli):
    run = cli("modes", "--json")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)
    assert data["formulation"] == "derived"
    f = data["natural_frequencies_hz"]
    assert f == sorted(f) and len(f) == 2
    assert data["zeros_hz"] == pytest.approx([134.7345], rel=1e-5)


def test_modes_both_formulations_agree(cli):
    d = json.loads(cli("modes", "--json").stdout)
    p = json.loads(cli("modes", "--json", "--formulation", "paper").stdout)
    assert p["formulation"] == "paper"
    assert p["natural_frequencies_hz"] == pytest.approx(d["natural_frequencies_hz"], rel=1e-10)


def test_modes_of_a_long_chain(cli):
    run = cli("modes", "--set", "chain.units=2000", "--lowest", "5", "--json")
    data = json.loads(run.stdout)
    assert len(data["natural_frequencies_hz"]) == 5 and data["total_modes"] == 4000
    assert data["method"] == "closed form for a uniform chain"


def test_modes_table(cli):
    run = cli("modes", "muscle_chain")
    assert run.code == 0 and "mode" in run.stdout and "Zeros of output/voltage" in run.stdout


def test_bode_csv(cli):
    run = cli("bode", "--csv", "--points", "50", "--fmin", "1 Hz", "--fmax", "300 Hz")
    rows = list(csv.reader(io.StringIO(run.stdout)))
    assert rows[0][0] == "frequency_hz" and len(rows) == 51
    assert float(rows[1][0]) == pytest.approx(1.0) and float(rows[-1][0]) == pytest.approx(300)


def test_bode_json_and_figure(cli, tmp_path):
    fig = tmp_path / "b.png"
    run = cli("bode", "--json", "--output", "phi_1", "--input", "force", "--figure", str(fig))
    data = json.loads(run.stdout)
    assert data["unit"] == "rad/N" and len(data["frequency_hz"]) == 1000
    assert fig.read_bytes()[:4] == b"\x89PNG"


def test_simulate_writes_csv_and_netcdf(cli, tmp_path):
    csv_path, nc_path = tmp_path / "s.csv", tmp_path / "s.nc"
    run = cli("simulate", "--input", "sine", "--amplitude", "5 V", "--duration", "0.05 s",
              "-o", str(csv_path), "--outputs", "output,phi_1")
    assert run.code == 0, run.stderr
    header = csv_path.read_text().splitlines()[0].split(",")
    assert header == ["time [s]", "voltage [V]", "output_nonlinear [m]", "phi_1_nonlinear [rad]",
                      "output_linear [m]", "phi_1_linear [rad]"]
    run = cli("simulate", "--duration", "0.05 s", "-o", str(nc_path), "--no-linear")
    assert run.code == 0, run.stderr
    ds = xr.open_dataset(nc_path, engine="scipy")
    assert ds["voltage"].attrs["units"] == "V" and "output_nonlinear" in ds
    ds.close()


def test_simulate_from_sampled_file(cli, tmp_path):
    data = tmp_path / "drive.csv"
    data.write_text("time [s],voltage [V]\n0,0\n0.01,10\n0.02,10\n")
    run = cli("simulate", "--input", str(data), "--duration", "0.02 s")
    assert run.code == 0, run.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["modes", "--formulation", "exact"], "formulation 'exact': expected one of derived"),
        (["modes", "muscle_chain", "--formulation", "paper"], "single-unit closed form only"),
        (["modes", "--lowest", "0"], "--lowest 0: expected a positive whole number"),
        (["modes", "--bias", "50 N"], "--bias = 50 N: expected a voltage"),
        (["bode", "--fmin", "100 Hz", "--fmax", "10 Hz"], "expected 0 < fmin < fmax"),
        (["bode", "--fmin", "100"], "--fmin = 100: the unit is missing"),
        (["modes", "--bias", "200 V"],
         "--bias = 200 V: expected a voltage from 0 V to the stack's maximum of 150 V"),
        (["bode", "--points", "100000000"], "the limit is 2 GiB; raise it with --max-memory"),
        (["bode", "--output", "phi_2"], "unit 2 does not exist"),
        (["bode", "--input", "current"], "input 'current': expected one of voltage, force"),
        (["bode", "--figure", "b.txt"], "--figure b.txt: expected a .png, .svg or .pdf"),
        (["simulate", "--input", "noise"], "--input noise: expected chirp, step, sine"),
        (["simulate", "-o", "x.txt"], "-o x.txt: expected a .csv or .nc"),
        (["simulate", "--duration", "-1 s"], "expected positive values"),
        (["simulate", "--sweep", "cubic"], "chirp method 'cubic'"),
        (["simulate", "--outputs", "speed"], "output 'speed'"),
    ],
)
def test_bad_dynamics_input(cli, args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    run = cli(*args)
    assert run.code == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], run.stderr
    assert list(tmp_path.iterdir()) == []
