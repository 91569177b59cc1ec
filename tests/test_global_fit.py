"""Identification from a start far off: LSCF poles, the stabilization diagram, and the
global start of the model fit (modal start by the inverse eigenproblem, Latin hypercube)."""

from __future__ import annotations

import numpy as np
import pytest

from cellact import designs
from cellact.analysis.fit import fit_model
from cellact.analysis.frequency import frequency_response
from cellact.analysis.modes import analyze_modes
from cellact.analysis.stabilization import lscf_poles, stabilization_diagram
from cellact.analysis.tune import Target, match_frequencies, parse_target
from cellact.dynamics.formulations import linearize
from cellact.measure.records import FRFRecord

SETS = ["damping.ratio=0.02"]
FREQS = np.geomspace(2.0, 600.0, 800)


def model_frf(design, noise: float = 0.0, seed: int = 3) -> FRFRecord:
    """The model's FRF on a 2-600 Hz grid, with multiplicative complex noise (relative)."""
    h = frequency_response(linearize(design), FREQS, markers=False).response[0]
    rng = np.random.default_rng(seed)
    h = h * (1 + noise * (rng.normal(size=h.shape) + 1j * rng.normal(size=h.shape)))
    return FRFRecord(FREQS, h, "model")


def test_lscf_recovers_the_poles_of_a_model_frf():
    """Exact data: LSCF returns the model's poles, to 1e-6 in frequency and 1e-4 in damping
    from order 12 (a continuous-time FRF is not rational in z = exp(jωTs), so the error
    shrinks with the order rather than vanishing: 8e-5 at order 8, measured)."""
    design = designs.load("paper_prototype", [*SETS, "layer2.k_x=40 N/mm"])
    truth = analyze_modes(linearize(design)).natural_frequencies_hz
    poles = lscf_poles(FREQS, model_frf(design).response, 12)
    found = np.abs(poles) / (2 * np.pi)
    zeta = -poles.real / np.abs(poles)
    for f in truth[truth < 600]:
        k = int(np.argmin(np.abs(found - f)))
        assert found[k] == pytest.approx(f, rel=1e-6)
        assert zeta[k] == pytest.approx(0.02, rel=1e-4)


def test_stabilization_picks_the_modes_and_not_the_noise():
    design = designs.load("paper_prototype", [*SETS, "layer2.k_x=40 N/mm"])
    truth = analyze_modes(linearize(design)).natural_frequencies_hz
    diagram = stabilization_diagram(model_frf(design, noise=0.02))
    in_band = truth[(truth > diagram.band_hz[0]) & (truth < diagram.band_hz[1])]
    assert len(diagram.modes_hz) == len(in_band) == 2
    np.testing.assert_allclose(diagram.modes_hz, in_band, rtol=2e-3)
    np.testing.assert_allclose(diagram.modes_damping, 0.02, rtol=0.1)
    rng = np.random.default_rng(11)
    noise = FRFRecord(FREQS, rng.normal(size=FREQS.size) + 1j * rng.normal(size=FREQS.size),
                      "noise")
    assert len(stabilization_diagram(noise).modes_hz) == 0


def test_inverse_eigenproblem_with_a_zero():
    """match_frequencies puts mode 1 and zero 1 where a known design has them."""
    start = designs.load("paper_prototype", SETS)
    truth = designs.load("paper_prototype", [*SETS, "layer2.k_x=30 N/mm", "layer2.k_y=9 N/mm"])
    result = analyze_modes(linearize(truth))
    targets = [Target(1, float(result.natural_frequencies_hz[0])),
               Target(1, float(result.zeros_hz[0]), "zero")]
    sol = match_frequencies(start, targets, ["layer2.k_x", "layer2.k_y"], [12e3, 4.3e3],
                            [1e3, 1e3], [1e6, 1e6], limits=False)
    np.testing.assert_allclose(np.exp(sol.x), [30e3, 9e3], rtol=1e-6)
    assert parse_target("zero1=80 Hz") == Target(1, 80.0, "zero")


@pytest.mark.parametrize("factor", [(10.0, 10.0), (10.0, 0.1)])
def test_fit_from_ten_times_off(factor):
    """Truth 10x away from the shipped file in k_x and k_y: the global start reaches it
    (the design's own start ends on a bound or elsewhere)."""
    start = designs.load("paper_prototype", SETS)
    kx, ky = 12e3 * factor[0], 4.3e3 * factor[1]
    truth = designs.load("paper_prototype", [*SETS, f"layer2.k_x={kx} N/m",
                                             f"layer2.k_y={ky} N/m"])
    result = fit_model(start, model_frf(truth, noise=0.01), ["k_x", "k_y"])
    np.testing.assert_allclose(result.values, [kx, ky], rtol=0.01)
    for (lo, hi), true in zip(result.ci95, (kx, ky), strict=True):
        assert lo <= true <= hi
    assert result.start in ("design", "measured modes", "hypercube") and result.starts >= 3


def test_joint_fit_of_the_wing_mass_experiment():
    """Sec. V-B: three records with wing masses 0.22, 0.45 and 0.9 g share one k_w and one
    m_c; the joint fit recovers both (to 1 % on model FRFs with 1 % noise), from the shipped
    values 11 N/m and 1.1 g with a truth of 20 N/m and 1.6 g."""
    from cellact.analysis.fit import FitRecord

    sets = ["damping.ratio=0.02", "load.wing_stiffness=20 N/m", "load.coupling_mass=1.6 g"]
    records = []
    for k, mass in enumerate((0.22e-3, 0.45e-3, 0.9e-3)):
        truth = designs.load("flapping_wing", [*sets, f"load.wing_mass={mass * 1e3} g"])
        records.append(FitRecord(model_frf(truth, noise=0.01, seed=k),
                                 {"load.wing_mass": mass}))
    start = designs.load("flapping_wing", ["damping.ratio=0.02"])
    result = fit_model(start, records, ["load.wing_stiffness", "load.coupling_mass"])
    np.testing.assert_allclose(result.values, [20.0, 1.6e-3], rtol=0.01)
    assert len(result.model_responses) == 3
    for (lo, hi), true in zip(result.ci95, (20.0, 1.6e-3), strict=True):
        assert lo <= true <= hi


def _write_frf_csv(path, frf: FRFRecord) -> None:
    """An FRF in the CSV that ``cellact frf -o`` writes (and ``fit`` reads)."""
    from cellact.cli.identify import _write_frf

    _write_frf(frf, path, ".csv")


def test_cli_joint_fit_with_per_record_values(cli, tmp_path):
    """``cellact fit DESIGN a.csv b.csv c.csv --per-record load.wing_mass=...``: the CLI path
    of the joint fit above, from FRF files."""
    import json

    sets = ["damping.ratio=0.02", "load.wing_stiffness=20 N/m", "load.coupling_mass=1.6 g"]
    files = []
    for k, mass in enumerate(("0.22 g", "0.45 g", "0.9 g")):
        truth = designs.load("flapping_wing", [*sets, f"load.wing_mass={mass}"])
        path = tmp_path / f"r{k}.csv"
        _write_frf_csv(path, model_frf(truth, noise=0.01, seed=k))
        files.append(str(path))
    run = cli("fit", "flapping_wing", *files, "--set", "damping.ratio=0.02", "--fit",
              "load.wing_stiffness,load.coupling_mass", "--per-record",
              "load.wing_mass=0.22 g,0.45 g,0.9 g", "--multistart", "4", "--json")
    assert run.code == 0, run.stderr
    data = json.loads(run.stdout)
    assert data["parameters"]["load.wing_stiffness"]["value"] == pytest.approx(20.0, rel=0.01)
    assert data["parameters"]["load.coupling_mass"]["value"] == pytest.approx(1.6e-3, rel=0.01)
    assert [r["values"]["load.wing_mass"] for r in data["records"]] == pytest.approx(
        [0.22e-3, 0.45e-3, 0.9e-3])
    assert data["start"] in ("design", "measured modes", "hypercube")


@pytest.mark.parametrize(("extra", "message"), [
    (("--per-record", "load.wing_mass=0.22 g,0.45 g"), "2 value(s) for 3 record(s)"),
    (("--per-record", "load.wing_mass"), "expected KEY="),
    (("--multistart", "-1"), "--multistart -1: expected from 0 to 256"),
    (("--per-record", "load.wing_stiffness=1 N/m,2 N/m,3 N/m"), "both fitted and given"),
])
def test_cli_joint_fit_refusals(refused, tmp_path, extra, message):
    truth = designs.load("flapping_wing", SETS)
    files = []
    for k in range(3):
        path = tmp_path / f"r{k}.csv"
        _write_frf_csv(path, model_frf(truth, seed=k))
        files.append(str(path))
    refused(("fit", "flapping_wing", *files, "--fit", "load.wing_stiffness", *extra), message)


def test_cli_per_record_value_of_a_single_record(cli, tmp_path):
    """One record with its own wing mass: the value is applied, not dropped."""
    import json

    truth = designs.load("flapping_wing", [*SETS, "load.wing_mass=0.9 g",
                                           "load.wing_stiffness=20 N/m"])
    path = tmp_path / "r.csv"
    _write_frf_csv(path, model_frf(truth, noise=0.01))
    run = cli("fit", "flapping_wing", str(path), "--set", "damping.ratio=0.02", "--fit",
              "load.wing_stiffness", "--per-record", "load.wing_mass=0.9 g", "--json")
    assert run.code == 0, run.stderr
    value = json.loads(run.stdout)["parameters"]["load.wing_stiffness"]["value"]
    assert value == pytest.approx(20.0, rel=0.01)
