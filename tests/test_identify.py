"""Identification: reading records, FRF estimation, fitting the model, the modal fit."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from scipy import signal

from cellact import designs
from cellact.analysis.fit import fit_model
from cellact.analysis.frequency import frequency_response, log_grid
from cellact.analysis.modal_fit import modal_fit
from cellact.analysis.signals import chirp
from cellact.analysis.simulate import simulate
from cellact.dynamics.formulations import linearize
from cellact.errors import DataError, ModelError
from cellact.measure.frf import estimate_frf
from cellact.measure.readers import Columns, read_record
from cellact.measure.records import FRFRecord, TimeRecord

TRUE = {"layer2.k_x": 15e3, "layer2.k_y": 3.5e3}
SETS = ["damping.ratio=0.03"]
FS = 2000.0


@pytest.fixture(scope="module")
def synthetic():
    """The experiment's chirp (0.3-500 Hz) at 0-10 V through the model with known k_x, k_y,
    sampled at 2 kHz, with 2 µm of sensor noise, a 0.4 mm offset and 1 µm resolution. (At the
    paper's 0-50 V the linear model swings 7.4 mm from rest, past the 3.6 mm to flat: a
    record of that would be snap-through, and fit refuses it, test_snap_through_refused.)"""
    true = designs.load("paper_prototype", [*SETS, "layer2.k_x=15 N/mm", "layer2.k_y=3.5 N/mm"])
    sim = simulate(true, chirp(8.0, 0.3, 500.0, 0.0, 10.0), 8.0, FS, linear=True)
    rng = np.random.default_rng(7)
    y = sim.linear["output"] + 0.4e-3 + rng.normal(0.0, 2e-6, len(sim.time))
    y = np.round(y / 1e-6) * 1e-6
    return sim.time, sim.voltage, y


def _csv(path, t, v, y):
    rows = ["time [ms],voltage [V],displacement [um]"]
    rows += [f"{a * 1e3:.6f},{b:.6f},{c * 1e6:.3f}" for a, b, c in zip(t, v, y, strict=True)]
    path.write_text("\n".join(rows) + "\n")
    return path


def test_csv_units_from_the_header(tmp_path, synthetic):
    t, v, y = synthetic
    rec = read_record(_csv(tmp_path / "d.csv", t, v, y))
    assert isinstance(rec, TimeRecord)
    assert rec.sample_rate == pytest.approx(FS, rel=1e-6)
    assert rec.output == pytest.approx(y, abs=1e-9)
    assert rec.output_name == "displacement [um]"


def test_tdms_with_channels_at_different_rates(tmp_path, synthetic):
    from nptdms import ChannelObject, TdmsWriter

    t, v, y = synthetic
    path = tmp_path / "d.tdms"
    with TdmsWriter(path) as w:
        w.write_segment([
            ChannelObject("rig", "Voltage", v, properties={"wf_increment": 1 / FS,
                                                           "unit_string": "V"}),
            ChannelObject("rig", "Displacement", y[::2] * 1e3,
                          properties={"wf_increment": 2 / FS, "unit_string": "mm"}),
        ])
    rec = read_record(path)
    assert rec.sample_rate == pytest.approx(FS, rel=1e-9)
    frf = estimate_frf(rec, fmin=1.0, fmax=400.0)
    model = frequency_response(linearize(designs.load("paper_prototype", [
        *SETS, "layer2.k_x=15 N/mm", "layer2.k_y=3.5 N/mm"])), frf.frequency_hz,
        markers=False).response[0]
    ok = frf.coherence > 0.9
    assert np.median(np.abs(frf.response[ok] / model[ok] - 1)) < 0.05


def test_lvm(tmp_path, synthetic):
    t, v, y = synthetic
    header = ("LabVIEW Measurement\nWriter_Version\t2\nSeparator\tTab\nDecimal_Separator\t.\n"
              "***End_of_Header***\n\nChannels\t2\nSamples\t{n}\t{n}\n"
              "Y_Unit_Label\tVolts\tm\nX_Dimension\tTime\tTime\n***End_of_Header***\n")
    body = "X_Value\tVoltage\tDisplacement\tComment\n"
    body += "\n".join(f"{a:.6f}\t{b:.6f}\t{c:.9f}" for a, b, c in zip(t, v, y, strict=True))
    path = tmp_path / "d.lvm"
    path.write_text(header.format(n=len(t)) + body + "\n")
    rec = read_record(path)
    assert rec.input == pytest.approx(v, abs=1e-6)
    assert rec.output == pytest.approx(y, abs=1e-9)


def test_uff_time_records_and_frf(tmp_path, synthetic):
    import pyuff

    t, v, y = synthetic
    common = {"rsp_node": 1, "rsp_dir": 1, "ref_node": 1, "ref_dir": 1,
              "abscissa_spec_data_type": 17, "ordinate_spec_data_type": 0,
              "orddenom_spec_data_type": 0, "z_axis_spec_data_type": 0}
    path = tmp_path / "d.uff"
    uff = pyuff.UFF(str(path))
    for name, data, unit in (("voltage", v, "V"), ("displacement", y * 1e3, "mm")):
        uff.write_sets(pyuff.prepare_58(func_type=1, id1=name, data=data, x=t,
                                        abscissa_spacing=1, abscissa_inc=1 / FS,
                                        abscissa_min=0.0, ordinate_axis_units_lab=unit,
                                        **common), mode="add")
    rec = read_record(path)
    assert isinstance(rec, TimeRecord) and rec.output == pytest.approx(y, abs=1e-9)
    f = log_grid(1, 400, 200)
    h = frequency_response(linearize(designs.paper_prototype()), f, markers=False).response[0]
    frf_path = tmp_path / "frf.uff"
    pyuff.UFF(str(frf_path)).write_sets(pyuff.prepare_58(
        func_type=4, id1="H", data=h * 1e6, x=f, abscissa_spacing=0, abscissa_inc=0.0,
        abscissa_min=1.0, ordinate_axis_units_lab="um", orddenom_axis_units_lab="V", **common),
        mode="add")
    frf = read_record(frf_path)
    assert isinstance(frf, FRFRecord) and frf.response == pytest.approx(h, rel=1e-6)


def test_h1_of_a_known_system_within_its_random_error():
    """H1 equals the transfer function within the coherence-based random error
    ε = sqrt((1 - γ²) / (2 n_d γ²)) (Bendat & Piersol, for |H1|)."""
    rng = np.random.default_rng(3)
    fs, n = 1000.0, 2**17
    x = rng.normal(size=n)
    b, a = signal.butter(2, 80, fs=fs)  # a known linear system
    y = signal.lfilter(b, a, x) + 0.05 * rng.normal(size=n)
    rec = TimeRecord(np.arange(n) / fs, x, y, "random")
    nseg = 1024
    frf = estimate_frf(rec, fmin=2.0, fmax=300.0, segment_s=nseg / fs, overlap=0.0)
    _, h = signal.freqz(b, a, worN=frf.frequency_hz, fs=fs)
    n_avg = n // nseg
    eps = np.sqrt((1 - frf.coherence) / (2 * n_avg * frf.coherence))
    within = np.abs(np.abs(frf.response) / np.abs(h) - 1) <= 3 * eps + 1e-3
    assert np.mean(within) > 0.98


@pytest.fixture(scope="module")
def measured(synthetic):
    t, v, y = synthetic
    return estimate_frf(TimeRecord(t, v, y, "synthetic"), fmin=1.0, segment_s=2.0)


def test_fit_recovers_known_parameters(measured):
    start = designs.load("paper_prototype", SETS)  # k_x = 12 N/mm, k_y = 4.3 N/mm
    result = fit_model(start, measured, ["k_x", "k_y"])
    for name, value, (lo, hi) in zip(result.names, result.values, result.ci95, strict=True):
        assert lo <= TRUE[name] <= hi, (name, value, lo, hi)
        assert value == pytest.approx(TRUE[name], rel=0.02)
    assert result.seconds < 30
    assert abs(result.correlation[0, 1]) < 1


def test_modal_fit_is_exact_on_a_model_frf():
    model = linearize(designs.load("paper_prototype", SETS))
    f = log_grid(1, 500, 600)
    h = frequency_response(model, f, markers=False).response[0]
    r = modal_fit(FRFRecord(f, h, "exact"), 2)
    assert r.natural_frequencies_hz == pytest.approx([40.994337, 291.621674], rel=1e-7)
    assert r.damping_ratios == pytest.approx([0.03, 0.03], rel=1e-6)
    assert r.zeros_hz == pytest.approx([134.734475], rel=1e-7)


def test_unidentifiable_parameters_say_so(measured):
    with pytest.raises(ModelError, match="cannot be told apart|not identifiable"):
        fit_model(designs.load("paper_prototype", SETS), measured, ["k_x", "layer2.body_width"])


def test_non_convergence_says_so(measured, monkeypatch):
    import cellact.analysis.fit as fit_mod

    real = fit_mod.least_squares

    def capped(*args, **kwargs):
        result = real(*args, **{**kwargs, "max_nfev": 2})
        return result

    monkeypatch.setattr(fit_mod, "least_squares", capped)
    with pytest.raises(ModelError, match="did not converge"):
        fit_model(designs.load("paper_prototype", SETS), measured, ["k_x", "k_y"])


def _write(tmp_path, text, name="d.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


GOOD = "".join(f"{i / 1000:.3f},{math.sin(i / 10):.6f},{math.cos(i / 7) * 1e-3:.9f}\n"
               for i in range(4000))
HEAD = "time [s],voltage [V],displacement [m]\n"


@pytest.mark.parametrize(
    ("text", "columns", "message"),
    [
        (HEAD + GOOD.replace("0.500,", "nan,", 1), None, "time has 1 NaN or infinite sample(s)"),
        (HEAD + GOOD.replace(",0.000000,", ",inf,", 1), None,
         "input 'voltage [V]' has 1 NaN or infinite sample(s), the first at sample 0"),
        (HEAD + GOOD.replace("0.010,", "0.008,", 1), None, "time is not increasing"),
        (HEAD + GOOD.replace("0.010,", "0.0095,", 1), None, "uneven time steps"),
        (HEAD + "0,1\n0.001,2\n", None, "line 2 has 2 values; the header has 3 columns"),
        (HEAD + GOOD, Columns(output="position"), "no column 'position' for the output; the "
         "columns are 'time [s]', 'voltage [V]', 'displacement [m]'"),
        ("a,b,c\n" + GOOD, None, "cannot tell which column is the time"),
        (HEAD + GOOD.replace("0.001000000\n", "x\n", 1), None, "a value is not a number"),
        (HEAD + "".join(f"{i / 1000:.3f},{math.sin(i / 10):.6f},"
                        f"{min(math.sin(i / 50), 0.8) * 1e-3:.9f}\n" for i in range(4000)),
         None, "output 'displacement [m]' is clipped"),
        (HEAD + GOOD, Columns(output_unit="N"), "the output unit = 'N': expected a unit of a "
         "length ([length])"),
        ("time [s],voltage [V],displacement\n" + GOOD, None, "the output column "
         "'displacement' has no unit; write it in the file (e.g. 'displacement [um]') or give "
         "--output-unit"),
        ("time,voltage [V],displacement [m]\n" + GOOD, None, "the time column 'time' has no "
         "unit; write it in the file (e.g. 'time [s]') or give --time-unit"),
        ("time [],voltage [V],displacement [m]\n" + GOOD, None, "the time column 'time []' has "
         "no unit"),
        (HEAD + GOOD, Columns(input="time"), "the column 'time [s]' is chosen for both the time "
         "and the input"),
        (HEAD, None, "expected a header row and data rows"),
        (HEAD + "0.0,1.0,2.0\n", None, "1 samples; expected at least 16"),
        (HEAD + "1," + "9" * 140_000 + ",3\n", None, "a field longer than 131072 characters"),
        (HEAD + "\n".join(f"{i / 1000:.3f},nan,nan" for i in range(40)), None,
         "input 'voltage [V]' has 40 NaN or infinite sample(s)"),
    ],
    ids=["nan time", "inf input", "time decreasing", "uneven time", "ragged rows",
         "missing column", "unknown columns", "not a number", "clipped", "bad unit",
         "no output unit", "no time unit", "empty unit", "one column twice", "header only",
         "one sample", "huge field", "nan rows"],
)
def test_bad_data(tmp_path, text, columns, message):
    with pytest.raises(DataError, match=message.replace("[", r"\[").replace("]", r"\]")
                       .replace("(", r"\(").replace(")", r"\)")):
        read_record(_write(tmp_path, text), columns)


def test_a_unit_given_for_a_header_without_one(tmp_path):
    text = "time [ms],voltage [V],displacement\n" + "".join(
        f"{i},{math.sin(i / 10):.6f},{math.cos(i / 7):.6f}\n" for i in range(400))
    rec = read_record(_write(tmp_path, text), Columns(output_unit="um"))
    assert rec.sample_rate == pytest.approx(1000.0)
    assert rec.output[0] == pytest.approx(1e-6)


@pytest.mark.parametrize(
    ("text", "message"),
    [("LabVIEW Measurement\n***End_of_Header***\n***End_of_Header***\n",
      "a LabVIEW header and no column names or data after it"),
     ("LabVIEW Measurement\n***End_of_Header***\n***End_of_Header***\nX_Value\tVoltage\n",
      "no data rows after the header"),
     ("LabVIEW Measurement\n***End_of_Header***\nY_Unit_Label\tV\tm\n***End_of_Header***\n"
      "X_Value\tVoltage\tDisplacement\n" + "".join(f"{i / 1000}\t{i}\t{i}\n" for i in range(40)),
      "the time column 'X_Value' has no unit"),
     ("LabVIEW Measurement\n***End_of_Header***\nX_Dimension\tTime\tTime\n"
      "***End_of_Header***\nX_Value\tVoltage\tDisplacement\n"
      + "".join(f"{i / 1000}\t{i}\t{i}\n" for i in range(40)),
      "the input column 'Voltage' has no unit")],
    ids=["header only", "names only", "no time dimension", "no unit labels"],
)
def test_bad_lvm(tmp_path, text, message):
    with pytest.raises(DataError, match=message):
        read_record(_write(tmp_path, text, "d.lvm"))


def _tdms(path, increment=1 / FS, unit="V", n=400):
    from nptdms import ChannelObject, TdmsWriter

    x = np.sin(np.arange(n) / 10)
    with TdmsWriter(path) as w:
        w.write_segment([
            ChannelObject("rig", "Voltage", x, properties={"wf_increment": increment,
                                                           "unit_string": unit}),
            ChannelObject("rig", "Displacement", x, properties={"wf_increment": increment,
                                                                "unit_string": "um"})])
    return path


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"increment": 0.0}, "channel 'Voltage' (wf_increment) = 0.0: expected a sample interval "
                          "greater than zero"),
     ({"increment": -1.0}, "expected a sample interval greater than zero"),
     ({"unit": ""}, "the input channel 'Voltage' has no unit; write it in the file"),
     ({"n": 1}, "the input has 1 samples; expected at least 16")],
    ids=["zero increment", "negative increment", "no unit", "one sample"],
)
def test_bad_tdms(tmp_path, kwargs, message):
    with pytest.raises(DataError, match=re.escape(message)):
        read_record(_tdms(tmp_path / "d.tdms", **kwargs))


def _uff(path, records):
    import pyuff

    common = {"rsp_node": 1, "rsp_dir": 1, "ref_node": 1, "ref_dir": 1,
              "abscissa_spec_data_type": 17, "ordinate_spec_data_type": 0,
              "orddenom_spec_data_type": 0, "z_axis_spec_data_type": 0}
    uff = pyuff.UFF(str(path))
    for name, data, x, unit in records:
        extra = {} if unit is None else {"ordinate_axis_units_lab": unit}
        uff.write_sets(pyuff.prepare_58(func_type=1, id1=name, data=data, x=x,
                                        abscissa_spacing=1, abscissa_inc=float(x[1] - x[0]),
                                        abscissa_min=0.0, **common, **extra), mode="add")
    return path


@pytest.mark.parametrize(
    ("records", "message"),
    [([("voltage", np.ones(40), np.zeros(40), "V"),
       ("displacement", np.ones(40), np.zeros(40), "m")],
      "abscissa_inc = 0.0: expected a sample interval greater than zero"),
     ([("voltage", np.sin(np.arange(40)), np.arange(40) / FS, None),
       ("displacement", np.ones(40), np.arange(40) / FS, "m")],
      "the input record 'voltage' has no unit; write it in the file"),
     ([("voltage", np.sin(np.arange(40)), np.arange(40) / FS, "V"),
       ("displacement", np.sin(np.arange(4000)), np.arange(4000) / FS, "m")],
      "channels of different lengths after resampling")],
    ids=["zero increment", "no unit", "lengths"],
)
def test_bad_uff(tmp_path, records, message):
    with pytest.raises(DataError, match=re.escape(message)):
        read_record(_uff(tmp_path / "d.uff", records))


@pytest.mark.parametrize(
    ("which", "message"),
    [("output", "the output is constant (0.001 in every sample); a frequency response needs "
                "it to vary"),
     ("input", "the input is constant")],
)
def test_constant_signal_is_refused_before_fitting(which, message):
    t = np.arange(4000) / 1000.0
    x = np.sin(2 * np.pi * 5 * t)
    rec = TimeRecord(t, x if which == "output" else np.ones_like(t),
                     np.full_like(t, 1e-3) if which == "output" else x, "d.csv")
    with pytest.raises(DataError, match=re.escape(message)):
        estimate_frf(rec, fmin=1.0)


@pytest.mark.parametrize(("segment", "message"), [
    (0.0, "segment 0 s: expected a length greater than zero"),
    (-5.0, "segment -5 s: expected a length greater than zero"),
    (math.inf, "segment inf s: expected a length greater than zero"),
    (100.0, "segment 100 s: longer than the record (3.999 s)"),
    (0.001, "segment 0.001 s: 1 samples at 1000 Hz; expected at least 16")])
def test_bad_segment(segment, message):
    t = np.arange(4000) / 1000.0
    rec = TimeRecord(t, np.sin(2 * np.pi * 5 * t), np.cos(2 * np.pi * 7 * t), "d.csv")
    with pytest.raises(DataError, match=re.escape(message)):
        estimate_frf(rec, fmin=1.0, segment_s=segment)


def test_record_too_short_for_the_band(tmp_path):
    rec = read_record(_write(tmp_path, HEAD + GOOD))
    with pytest.raises(DataError, match="too short for 0.1 Hz"):
        estimate_frf(rec, fmin=0.1)


def test_unknown_and_missing_files(tmp_path):
    with pytest.raises(DataError, match="unknown data format"):
        read_record(tmp_path / "d.xlsx")
    with pytest.raises(DataError, match="no such data file"):
        read_record(tmp_path / "d.csv")


def test_cli_frf_and_fit(cli, tmp_path, synthetic):
    t, v, y = synthetic
    data = _csv(tmp_path / "d.csv", t, v, y)
    run = cli("frf", str(data), "--segment", "2 s", "--fmin", "1 Hz", "-o",
              str(tmp_path / "frf.csv"), "--figure", str(tmp_path / "frf.png"))
    assert run.code == 0, run.stderr
    assert (tmp_path / "frf.csv").read_text().startswith("frequency_hz,real,imag")
    out = tmp_path / "fitted.toml"
    run = cli("fit", "paper_prototype", str(data), "--fit", "k_x,k_y", "--set",
              "damping.ratio=0.03", "--segment", "2 s", "-o", str(out), "--json")
    assert run.code == 0, run.stderr
    result = json.loads(run.stdout)
    for name, p in result["parameters"].items():
        assert p["ci95_low"] <= TRUE[name] <= p["ci95_high"]
    assert len(result["natural_frequencies_hz"]) == 2 and out.exists()
    again = cli("fit", "paper_prototype", str(data), "-o", str(out))
    assert again.code == 2 and "never overwrites" in again.stderr
    bad = cli("fit", "paper_prototype", str(tmp_path / "none.csv"))
    assert bad.code == 2 and bad.stderr.strip() == f"error: {tmp_path / 'none.csv'}: no such " \
                                                   "data file"


def test_report_with_data(tmp_path, synthetic):
    import subprocess
    import sys

    t, v, y = synthetic
    data = _csv(tmp_path / "d.csv", t, v, y)
    run = subprocess.run([sys.executable, "-m", "cellact", "report", "--set",
                          "damping.ratio=0.03", "--data", str(data), "-o", "out"],
                         cwd=tmp_path, text=True, capture_output=True, timeout=300)
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    params = summary["identification"]["parameters"]
    assert set(params) == set(TRUE)
    assert (tmp_path / "out" / "figures" / "fit.png").exists()


@pytest.mark.parametrize("fmt", ["csv", "tdms", "lvm", "uff"])
def test_cli_fit_in_every_format(cli, tmp_path, synthetic, fmt):
    """From a raw chirp record to a fitted design file, by the command line, in each format."""
    t, v, y = synthetic
    if fmt == "csv":
        data = _csv(tmp_path / "d.csv", t, v, y)
    elif fmt == "tdms":
        from nptdms import ChannelObject, TdmsWriter

        data = tmp_path / "d.tdms"
        with TdmsWriter(data) as w:
            w.write_segment([ChannelObject("rig", name, x, properties={
                "wf_increment": 1 / FS, "unit_string": unit})
                for name, x, unit in (("voltage", v, "V"), ("displacement", y * 1e6, "um"))])
    elif fmt == "lvm":
        data = tmp_path / "d.lvm"
        data.write_text("LabVIEW Measurement\n***End_of_Header***\nX_Dimension\tTime\tTime\n"
                        "Y_Unit_Label\tV\tm\n***End_of_Header***\n"
                        "X_Value\tvoltage\tdisplacement\n"
                        + "\n".join(f"{a:.6f}\t{b:.6f}\t{c:.9f}"
                                    for a, b, c in zip(t, v, y, strict=True)) + "\n")
    else:
        import pyuff

        data = tmp_path / "d.uff"
        common = {"rsp_node": 1, "rsp_dir": 1, "ref_node": 1, "ref_dir": 1,
                  "abscissa_spec_data_type": 17, "ordinate_spec_data_type": 0,
                  "orddenom_spec_data_type": 0, "z_axis_spec_data_type": 0}
        uff = pyuff.UFF(str(data))
        for name, x, unit in (("voltage", v, "V"), ("displacement", y, "m")):
            uff.write_sets(pyuff.prepare_58(func_type=1, id1=name, data=x, x=t,
                                            abscissa_spacing=1, abscissa_inc=1 / FS,
                                            abscissa_min=0.0, ordinate_axis_units_lab=unit,
                                            **common), mode="add")
    out = tmp_path / "fitted.toml"
    run = cli("fit", "paper_prototype", str(data), "--set", "damping.ratio=0.03", "--segment",
              "2 s", "-o", str(out), "--json")
    assert run.code == 0, run.stderr
    for name, p in json.loads(run.stdout)["parameters"].items():
        assert p["ci95_low"] <= TRUE[name] <= p["ci95_high"], (fmt, name, p)
    from cellact.design import load_design

    fitted = load_design(out)
    assert fitted.layers[1].k_x == pytest.approx(TRUE["layer2.k_x"], rel=0.03)


def test_snap_through_refused(cli, tmp_path, synthetic):
    """The same record scaled to the paper's 0-50 V swings past flat: fit and report refuse
    it with the reason and no output; --insist fits it."""
    t, v, y = synthetic
    data = tmp_path / "snap.csv"
    _csv(data, t, 5 * v, 5 * (y - 0.4e-3) + 0.4e-3)
    run = cli("fit", "paper_prototype", str(data), "--set", "damping.ratio=0.03",
              "--segment", "2 s", "-o", str(tmp_path / "f.toml"))
    assert run.code == 2
    assert "from rest to flat: the record shows snap-through" in run.stderr
    assert "--insist" in run.stderr and len(run.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "f.toml").exists()
    run = cli("report", "paper_prototype", "--data", str(data), "-o", str(tmp_path / "r"))
    assert run.code == 2 and "snap-through" in run.stderr
    assert not (tmp_path / "r").exists()
    run = cli("fit", "paper_prototype", str(data), "--set", "damping.ratio=0.03",
              "--segment", "2 s", "--insist", "--multistart", "0", "--bootstrap", "0")
    assert "snap-through" not in run.stderr
