"""The command line behaves the same in every command: short names, unknown keys, units,
voltage limits, resource limits, tables in a pipe, the design used without a FILE, frf
output read by fit, the designed compensator written back, and one top-level handler."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cellact.design.file import load_design


def _cellact(*args: str, cwd: Path, env: dict[str, str] | None = None
             ) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cellact", *args], cwd=cwd, text=True,
                          capture_output=True, timeout=300, env=env)


# ---- one resolver for short names ---------------------------------------------------------

def test_short_names_resolve_the_same_in_every_command(cli):
    run = cli("validate", "--set", "k_x=10 N/mm", "--set", "zeta=0.02", "--json")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)
    assert "10 N/mm" in json.dumps(data) or "10000" in json.dumps(data)
    run = cli("sweep", "--vary", "k_x=5 N/mm..10 N/mm:2", "--json")
    assert run.code == 0, run.stderr
    run = cli("sweep", "--vary", "k_x=5 N/mm..10 N/mm:2")
    assert "paper prototype: layer2.k_x (2 points)" in run.stdout
    run = cli("sample", "--vary", "k_x=12 N/mm ± 5 %", "--samples", "8", "--modes", "1")
    assert run.code == 0 and "layer2.k_x" in run.stdout, run.stderr
    run = cli("tune", "--target", "mode1=40 Hz", "--free", "k_x", "--bounds",
              "k_x=5 N/mm..20 N/mm", "--json")
    assert run.code == 0, run.stderr
    assert list(json.loads(run.stdout)["free"]) == ["layer2.k_x"]


@pytest.mark.parametrize("args", [
    ["tune", "--target", "mode1=40 Hz", "--free", "k_z"],
    ["tune", "--target", "mode1=40 Hz", "--free", "k_x", "--bounds", "k_z=1 N/mm..2 N/mm"],
    ["sweep", "--vary", "k_z=1 N/mm..2 N/mm:2"],
    ["sample", "--vary", "k_z=1 N/mm ± 5 %"],
    ["fit", "paper_prototype", "no-data.csv", "--fit", "k_z"],
])
def test_an_unknown_key_lists_the_valid_ones(cli, args):
    run = cli(*args)
    assert run.code == 2 and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert "one of )" not in run.stderr
    line = run.stderr
    assert ("short name: k_x, k_y" in line or "layer2.k_x" in line or "k_x" in line), line


def test_an_unknown_key_message(cli):
    run = cli("sweep", "--vary", "k_z=1 N/mm..2 N/mm:2")
    assert run.stderr.strip() == (
        "error: --vary k_z: not a value of the design (expected a key path in layer1..layer2, "
        "stack, chain, drive, damping (e.g. layer2.k_x, chain.units) or a short name: k_x, k_y, "
        "suspended_mass, theta0, oblique_link_mass, side_link_mass, output_link_mass, "
        "oblique_link_inertia, damping_ratio, zeta, force_per_volt, f0, zeta_1, zeta_2, ...)")
    run = cli("tune", "--target", "mode1=40 Hz", "--free", "layer2.flexure.depth")
    assert "expected one of layer2.flexure.modulus, layer2.flexure.width" in run.stderr


# ---- a dimensional option without a unit ---------------------------------------------------

@pytest.mark.parametrize(("args", "option", "value"), [
    (["statics"], "--voltage", "100"),
    (["modes"], "--bias", "5"),
    (["bode"], "--fmin", "1"),
    (["bode"], "--fmax", "300"),
    (["simulate"], "--duration", "5"),
    (["simulate"], "--sample-rate", "1000"),
    (["simulate", "--input", "sine"], "--frequency", "40"),
    (["resonate"], "--amplitude", "1"),
    (["resonate"], "--duration", "5"),
    (["servo", "--design"], "--bandwidth", "1"),
    (["servo"], "--step", "0.1"),
])
def test_a_bare_number_is_refused_the_same_way(cli, args, option, value):
    run = cli(*args, option, value)
    assert run.code == 2, run.stderr
    line = run.stderr.strip()
    assert len(line.splitlines()) == 1
    assert line.startswith(f"error: {option} = {value}: the unit is missing; expected ")


def test_max_memory_needs_a_unit(cli):
    run = cli("bode", "--max-memory", "8")
    assert run.code == 2
    assert run.stderr.strip() == ("error: --max-memory = '8': expected a size with its unit, "
                                  'e.g. "8 GiB"')


# ---- voltages against the stack's limits ---------------------------------------------------

@pytest.mark.parametrize(("args", "message"), [
    (["statics", "--voltage", "1000 V"],
     "--voltage = 1000 V: expected a voltage from 0 V to the stack's maximum of 150 V"),
    (["statics", "--voltage", "-5 V"],
     "--voltage = -5 V: expected a voltage from 0 V to the stack's maximum of 150 V"),
    (["modes", "--bias", "1000 V"],
     "--bias = 1000 V: expected a voltage from 0 V to the stack's maximum of 150 V"),
    (["bode", "--bias", "151 V"],
     "--bias = 151 V: expected a voltage from 0 V to the stack's maximum of 150 V"),
    (["simulate", "--input", "sine", "--amplitude", "300 V"],
     "reaches 300 V; expected a drive from -150 V to the stack's maximum of 150 V"),
    (["simulate", "--input", "step", "--amplitude", "300 V"],
     "reaches 300 V; expected a drive from -150 V to the stack's maximum of 150 V"),
    (["simulate", "--input", "sine", "--amplitude", "10 V", "--offset", "145 V"],
     "reaches 155 V; expected a drive from -150 V to the stack's maximum of 150 V"),
    (["simulate", "--input", "chirp", "--vmax", "300 V"],
     "reaches 300 V; expected a drive from -150 V to the stack's maximum of 150 V"),
    (["simulate", "--input", "chirp", "--vmin", "-200 V", "--vmax", "0 V"],
     "reaches -200 V; expected a drive from -150 V to the stack's maximum of 150 V"),
    (["resonate", "--amplitude", "100 V"],
     "reaches 175 V; expected a drive from -150 V to the stack's maximum of 150 V"),
])
def test_voltages_are_checked_against_the_stack(cli, args, message):
    run = cli(*args, *(["--duration", "0.05 s"] if args[0] == "simulate" else []))
    assert run.code == 2, run.stdout + run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and message in run.stderr, run.stderr


def test_a_drive_file_is_checked_too(cli, tmp_path):
    drive = tmp_path / "drive.csv"
    drive.write_text("time [s],voltage [V]\n0,0\n0.01,500\n0.02,0\n")
    run = cli("simulate", "--input", str(drive), "--duration", "0.02 s")
    assert run.code == 2 and "reaches 500 V" in run.stderr, run.stderr


# ---- resource estimates -------------------------------------------------------------------

@pytest.mark.parametrize(("args", "what"), [
    (["bode", "--points", "100000000"], "for 1e+08 frequencies × 1 output of a 2-coordinate "
                                        "model"),
    (["simulate", "--duration", "100000 s"], "for 5e+08 samples (100000 s at 5000 Hz)"),
    (["simulate", "--set", "chain.units=100000", "--duration", "1 s"],
     "× 400,000 states"),
    (["report", "--set", "chain.units=100000", "-o", "r"], "a report of a 200,000-coordinate"),
    (["bode", "--points", "1000", "--max-memory", "1 KiB"], "the limit is 1 KiB"),
])
def test_runs_beyond_the_memory_limit_are_refused_with_the_estimate(cli, tmp_path, monkeypatch,
                                                                    args, what):
    import time

    monkeypatch.chdir(tmp_path)
    start = time.perf_counter()
    run = cli(*args)
    assert run.code == 2, run.stderr
    line = run.stderr.strip()
    assert len(line.splitlines()) == 1 and line.startswith("error: would need ~")
    assert what in line and "raise it with --max-memory" in line, line
    assert time.perf_counter() - start < 60
    assert list(tmp_path.iterdir()) == []


def test_the_limit_can_be_raised(cli):
    run = cli("bode", "--points", "200000", "--max-memory", "1 MiB")
    assert run.code == 2 and "the limit is 1 MiB" in run.stderr
    run = cli("bode", "--points", "200000", "--max-memory", "4 GiB")
    assert run.code == 0, run.stderr


# ---- tables in a pipe ---------------------------------------------------------------------

def test_tables_keep_their_full_keys_in_a_pipe(tmp_path):
    run = _cellact("sweep", "--vary", "layer2.flexure.thickness=0.05 mm..0.2 mm:3",
                   "--vary", "layer2.oblique_link_inertia=1e-9 kg*m^2..2e-9 kg*m^2:2",
                   cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "…" not in run.stdout
    assert "layer2.flexure.thickness × layer2.oblique_link_inertia" in run.stdout \
        or ("layer2.flexure.thickness" in run.stdout
            and "layer2.oblique_link_inertia" in run.stdout)
    assert "natural_frequency, mode 1" in run.stdout
    run = _cellact("validate", "flapping_wing", cwd=tmp_path)
    assert run.returncode == 0 and "…" not in run.stdout


# ---- the design used without a FILE -------------------------------------------------------

def test_servo_without_a_file_uses_a_design_with_a_servo_loop(cli):
    run = cli("servo", "--json")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)
    assert data["output"] == "load_1" and data["input"] == "force"


def test_resonate_without_a_file_drives_the_flapping_wing(cli):
    run = cli("resonate", "--duration", "2 s", "--json")
    assert run.code == 0, run.stderr
    assert json.loads(run.stdout)["natural_frequency_hz"][0] > 0


def test_tuning_the_load_without_a_file_uses_the_flapping_wing(cli):
    run = cli("tune", "--target", "mode1=30 Hz", "--free", "load.wing_mass", "--json")
    assert run.code == 0, run.stderr
    assert json.loads(run.stdout)["targets"][0]["achieved_hz"] == pytest.approx(30, rel=1e-6)
    run = cli("sweep", "--vary", "load.wing_mass=0.2 g..1 g:3", "--json")
    assert run.code == 0, run.stderr


# ---- frf output is fit input --------------------------------------------------------------

def test_frf_output_is_fit_input(tmp_path):
    rec, frf_csv, frf_nc = tmp_path / "rec.csv", tmp_path / "frf.csv", tmp_path / "frf.nc"
    run = _cellact("simulate", "--duration", "4 s", "--sample-rate", "2000 Hz", "--no-linear",
                   "-o", str(rec), cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    for out in (frf_csv, frf_nc):
        run = _cellact("frf", str(rec), "--fmin", "2 Hz", "--fmax", "400 Hz", "-o", str(out),
                       cwd=tmp_path)
        assert run.returncode == 0, run.stderr
    fits = []
    for source in (rec, frf_csv, frf_nc):
        run = _cellact("fit", "paper_prototype", str(source), "--fmin", "2 Hz", "--fmax",
                       "400 Hz", "--json", cwd=tmp_path)
        assert run.returncode == 0, run.stderr
        fits.append(json.loads(run.stdout)["parameters"])
    for name, truth in (("layer2.k_x", 12e3), ("layer2.k_y", 4.3e3)):
        values = [f[name]["value"] for f in fits]
        # the same FRF read back from either file fits the same; the record itself is fitted
        # through its Welch estimate (fit_model's through_estimator), a file's FRF to H
        assert values[2] == pytest.approx(values[1], rel=1e-6)
        assert values[0] == pytest.approx(values[1], rel=2e-3)
        assert values[0] == pytest.approx(truth, rel=0.05)


# ---- the designed compensator, written back -----------------------------------------------

def test_servo_design_writes_the_compensator_back(tmp_path):
    from cellact.analysis.servo import expand
    from cellact.design.compensator import parse_compensator

    new = tmp_path / "new.toml"
    run = _cellact("servo", "--design", "--bandwidth", "1 Hz", "-o", str(new), "--json",
                   cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    designed = json.loads(run.stdout)["compensator"]
    written = load_design(new)
    assert written.servo is not None and written.servo.output == "load_1"
    c = expand([parse_compensator(written.servo.compensator)])
    s = 2j * np.pi * np.array([0.1, 1.0, 10.0])
    ratio = np.polyval(c.num, s) / np.polyval(c.den, s)
    want = np.polyval(designed["num"], s) / np.polyval(designed["den"], s)
    np.testing.assert_allclose(ratio, want, rtol=1e-9)
    run = _cellact("servo", str(new), "--json", cwd=tmp_path)  # the new file's own loop
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["stable"] is True


# ---- one top-level handler ----------------------------------------------------------------

def test_the_handler_maps_a_bug_to_one_line_and_status_70(capsys):
    from cellact.cli import handle

    assert handle(ZeroDivisionError("float division by zero")) == 70
    err = capsys.readouterr().err
    assert err == ("cellact: internal error: ZeroDivisionError: float division by zero — "
                   "please report it with the command you ran\n")
    assert handle(KeyError("a\nmulti-line\nmessage")) == 70
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_the_handler_maps_user_errors_and_interrupts(capsys):
    from cellact.cli import handle
    from cellact.errors import DesignError

    assert handle(DesignError("layer2.k_x = 0 N/mm: expected more than 0")) == 2
    assert capsys.readouterr().err == "error: layer2.k_x = 0 N/mm: expected more than 0\n"
    assert handle(KeyboardInterrupt()) == 130
    assert capsys.readouterr().err == "cellact: interrupted\n"


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_a_real_internal_error_is_one_line_and_status_70(tmp_path):
    with open("/dev/full", "w") as full:  # stdout on a full disk: no command expects that
        run = subprocess.run([sys.executable, "-m", "cellact", "validate"], cwd=tmp_path,
                             text=True, stdout=full, stderr=subprocess.PIPE, timeout=120)
    assert run.returncode == 70
    assert run.stderr == ("cellact: internal error: OSError: [Errno 28] No space left on "
                          "device — please report it with the command you ran\n")
    env = {**os.environ, "CELLACT_DEBUG": "1"}
    with open("/dev/full", "w") as full:
        run = subprocess.run([sys.executable, "-m", "cellact", "validate"], cwd=tmp_path,
                             text=True, stdout=full, stderr=subprocess.PIPE, timeout=120,
                             env=env)
    assert run.returncode == 70 and "Traceback" in run.stderr


def test_a_user_error_is_one_line_and_status_2(tmp_path):
    run = _cellact("statics", "--voltage", "100", cwd=tmp_path)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr == ('error: --voltage = 100: the unit is missing; expected a voltage '
                          '([electric potential]), e.g. "150 V"\n')
    run = _cellact("statics", "--no-such-option", cwd=tmp_path)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1
