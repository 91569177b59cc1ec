"""The main job, run as a user runs it: ``cellact report`` in a subprocess."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest


def _cellact(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cellact", *args], cwd=cwd, text=True,
                          capture_output=True, timeout=300)


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("run")
    run = _cellact("report", "-o", "out", cwd=cwd)
    assert run.returncode == 0, run.stderr
    assert "report written to" in run.stdout
    return cwd / "out"


def test_report_writes_its_files(report_dir):
    html = (report_dir / "index.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and html.rstrip().endswith("</html>")
    assert html.count("<svg") >= 2  # figures are inline: the page stands alone
    assert "src=" not in html  # nothing loaded from elsewhere
    for name in ("rhombus_layer2", "stroke_voltage", "mode_shapes", "bode", "chirp_response"):
        assert (report_dir / "figures" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert "<svg" in (report_dir / "figures" / f"{name}.svg").read_text()


def test_report_summary(report_dir):
    summary = json.loads((report_dir / "summary.json").read_text())
    assert summary["sections"] == ["design", "statics", "modes", "frequency_response",
                                   "chirp_response", "load", "servo", "resonant_drive",
                                   "identification"]
    assert summary["design"]["name"] == "paper prototype"
    assert summary["statics"]["free_displacement"]["kinematic"] == pytest.approx(
        2.50764867097e-3, rel=1e-10)
    assert {f["name"] for f in summary["figures"]} == {
        "rhombus_layer2", "stroke_voltage", "mode_shapes", "bode", "chirp_response"}
    assert summary["modes"]["derived"]["natural_frequencies_hz"] == pytest.approx(
        summary["modes"]["paper"]["natural_frequencies_hz"], rel=1e-10)
    assert summary["modes"]["paper"]["zeros_hz"] == pytest.approx([134.7345], rel=1e-5)
    assert summary["chirp_response"]["duration_s"] == 1.0


def test_report_has_paper_table(report_dir):
    html = (report_dir / "index.html").read_text()
    assert "The paper&#x27;s prototype and this design" in html
    assert "3.08 mm" in html and "2.49 mm" in html


def test_failed_report_writes_nothing(tmp_path):
    run = _cellact("report", "--set", "layer2.theta0=95 deg", "-o", "out", cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        "error: layer2.theta0 = 95 deg: expected an angle in (0 deg, 90 deg)"]
    assert list(tmp_path.iterdir()) == []


def test_report_never_replaces_other_folders(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    run = _cellact("report", "-o", "mine", cwd=tmp_path)
    assert run.returncode == 2 and "holds no cellact report" in run.stderr
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep me"


def test_report_never_overwrites_its_input(tmp_path, report_dir):
    design = report_dir.parent / "copy-dir"
    design.mkdir(exist_ok=True)
    (design / "summary.json").write_text("{}")
    from cellact import designs

    (design / "d.toml").write_text(designs.path("paper_prototype").read_text())
    run = _cellact("report", str(design / "d.toml"), "-o", str(design), cwd=tmp_path)
    assert run.returncode == 2 and "holds the input file" in run.stderr
    assert (design / "d.toml").exists()


def test_flapping_report_has_the_studies(tmp_path):
    run = _cellact("report", "flapping_wing", "-o", "out", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    first = summary["load"]["first_mode_hz"]["derived"]
    assert first == sorted(first, reverse=True)  # halved, nominal, doubled
    assert summary["servo"]["paper_compensator_derived"]["stable"] is False
    assert all(p["stable"] for p in summary["servo"]["designed"]["plants"])
    assert summary["resonant_drive"]["amplification"] > 1
    for name in ("wing_mass_bode", "servo_step", "resonant_drive"):
        assert (tmp_path / "out" / "figures" / f"{name}.png").exists()
