"""The main job, run as a user runs it: ``cellact report`` in a subprocess.

The report of every built-in design is built once (:mod:`report_builds`) and read by
these tests and by the browser test.
"""

from __future__ import annotations

import csv
import html
import json
import re
from pathlib import Path

import pytest

from cellact import designs
from report_builds import cellact, reports


def _page(name: str) -> str:
    """The report's page, its character references read (``&#x27;`` as ``'``)."""
    page = (reports()[name] / "index.html").read_text(encoding="utf-8")
    return re.sub(r"[ \n]+", " ", html.unescape(page))


def _prose(page: str) -> str:
    """The page without its figures, styles and the embedded design file."""
    for tag in ("svg", "style", "pre"):
        page = re.sub(rf"<{tag}.*?</{tag}>", "", page, flags=re.S)
    return page


@pytest.fixture(scope="module")
def report_dir() -> Path:
    return reports()["paper_prototype"]


def test_report_writes_its_files(report_dir):
    page = (report_dir / "index.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert "<meta name='viewport' content='width=device-width, initial-scale=1'>" in page
    assert page.count("<svg") >= 2  # figures are inline: the page stands alone
    assert "src=" not in page  # nothing loaded from elsewhere
    for name in ("rhombus_layer2", "stroke_voltage", "mode_shapes", "bode", "chirp_response"):
        assert (report_dir / "figures" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert "<svg" in (report_dir / "figures" / f"{name}.svg").read_text()
        for ext in ("png", "svg", "csv"):
            assert f"href='figures/{name}.{ext}'" in page


def test_figures_and_tables_are_numbered_and_listed():
    page = _page("paper_prototype")
    figures = re.findall(r"<b>Figure (\d+)\.</b>", page)
    tables = re.findall(r"<b>Table (\d+)\.</b>", page)
    assert figures == [str(k) for k in range(1, len(figures) + 1)] and len(figures) == 7
    assert tables == [str(k) for k in range(1, len(tables) + 1)] and len(tables) > 10
    nav = page[page.index("<nav"):page.index("</nav>")]
    assert "2.3 Against the paper's prototype" in nav  # subsections in the contents
    for anchor in re.findall(r"href='#([^']+)'", nav):
        assert f"id='{anchor}'" in page
    assert "@page" in page and "break-inside:avoid" in page and "overflow-x:auto" in page


def test_each_curve_is_a_csv(report_dir):
    with (report_dir / "figures" / "stroke_voltage.csv").open() as f:
        rows = list(csv.reader(f))
    assert any("voltage (V)" in c for c in rows[0]) and any("(mm)" in c for c in rows[0])
    assert len(rows) == 42  # the header and 41 voltages
    assert float(rows[-1][0]) == pytest.approx(150.0)


def test_the_inputs_are_embedded(report_dir):
    page = (report_dir / "index.html").read_text()
    assert "cellact report paper_prototype -o paper_prototype" in page
    assert 'reference = &quot;paper-prototype&quot;' in page  # the file, escaped


def test_report_summary(report_dir):
    summary = json.loads((report_dir / "summary.json").read_text())
    assert summary["sections"] == ["design", "statics", "modes", "frequency_response",
                                   "chirp_response", "power"]
    assert set(summary["not_shown"]) == {"Load and resonance tuning", "Wing-position servo",
                                         "Resonant drive", "Identification from measurements"}
    assert summary["design"]["name"] == "paper prototype"
    assert summary["design"]["drive"]["force_per_volt"] == pytest.approx(0.062)
    assert summary["statics"]["free_displacement"]["kinematic"] == pytest.approx(
        2.50764867097e-3, rel=1e-10)
    assert {f["name"] for f in summary["figures"]} == {
        "rhombus_layer2", "stroke_voltage", "mode_shapes", "bode", "chirp_response",
        "admittance", "power"}
    assert summary["modes"]["derived"]["natural_frequencies_hz"] == pytest.approx(
        summary["modes"]["paper"]["natural_frequencies_hz"], rel=1e-10)
    assert summary["modes"]["paper"]["zeros_hz"] == pytest.approx([134.7345], rel=1e-5)
    assert summary["chirp_response"]["duration_s"] == 1.0


def test_report_has_paper_table():
    page = _page("paper_prototype")
    assert "The paper's prototype and this model" in page
    assert "3.08 mm" in page and "2.49 mm" in page
    assert "within 0.03 % of the paper's 134.7 Hz" in page  # computed, not stated


@pytest.mark.parametrize("name", ["three_layer", "muscle_chain"])
def test_no_paper_comparison_for_other_designs(name):
    prose = _prose(_page(name))
    for paper in ("paper's prototype", "the paper's 134.7", "3.08 mm", "paper, theory",
                  "paper, measured", "49.3 Hz", "the paper's claim", "against the paper"):
        assert paper not in prose, paper
    assert "A design of its own" in prose


def test_flapping_report_compares_the_wing_not_the_prototype():
    prose = _prose(_page("flapping_wing"))
    assert "paper, measured" in prose  # the wing-mass table (Sec. V-B)
    assert "The paper's prototype and this model" not in prose
    assert "the paper's claim" in prose  # Sec. V-C's margins
    assert "s⁴" in prose  # the paper's G_c, factored


@pytest.mark.parametrize("name", designs.names())
def test_one_number_format_and_no_internal_names(name):
    prose = _prose(_page(name))
    text = re.sub(r"<[^>]+>", " ", prose)
    assert not re.search(r"\d[eE][+-]?\d", text), re.search(r".{30}\d[eE][+-]?\d.{10}", text)
    assert not re.search(r"\d{4,} µm|\d{5,} N/mm", text)
    assert "load_1" not in text and "test_" not in text
    assert not re.search(r"\d{4}-\d\d-\d\d \d\d:\d\d", text)  # no timestamp


@pytest.mark.parametrize("name", designs.names())
def test_no_stub_sections(name):
    page = _page(name)
    sections = re.findall(r"<section><h2 id='([^']+)'>.*?</section>", page, flags=re.S)
    bodies = re.findall(r"<section>(.*?)</section>", page, flags=re.S)
    assert len(sections) == len(bodies) >= 4
    for key, body in zip(sections, bodies, strict=True):
        if key != "inputs":
            assert "class='table'" in body or "<figure" in body, key


def test_report_is_byte_identical_run_to_run(tmp_path):
    first = reports()["paper_prototype"]
    run = cellact("report", "paper_prototype", "-o", "paper_prototype", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    second = tmp_path / "paper_prototype"
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(second) for p in second.rglob("*") if p.is_file())
    for path in files:
        assert (first / path).read_bytes() == (second / path).read_bytes(), path


def test_failed_report_writes_nothing(tmp_path):
    run = cellact("report", "--set", "layer2.theta0=95 deg", "-o", "out", cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        "error: layer2.theta0 = 95 deg: expected an angle in (0 deg, 90 deg)"]
    assert list(tmp_path.iterdir()) == []


def test_report_never_replaces_other_folders(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    run = cellact("report", "-o", "mine", cwd=tmp_path)
    assert run.returncode == 2 and "holds no cellact report" in run.stderr
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep me"


def test_report_never_overwrites_its_input(tmp_path):
    design = tmp_path / "copy-dir"
    design.mkdir()
    (design / "summary.json").write_text("{}")
    (design / "d.toml").write_text(designs.path("paper_prototype").read_text())
    run = cellact("report", str(design / "d.toml"), "-o", str(design), cwd=tmp_path)
    assert run.returncode == 2 and "holds the input file" in run.stderr
    assert (design / "d.toml").exists()


def test_flapping_report_has_the_studies():
    out = reports()["flapping_wing"]
    summary = json.loads((out / "summary.json").read_text())
    first = summary["load"]["first_mode_hz"]["derived"]
    assert first == sorted(first, reverse=True)  # halved, nominal, doubled
    assert summary["servo"]["paper_compensator_derived"]["stable"] is False
    assert all(p["stable"] for p in summary["servo"]["designed"]["plants"])
    assert summary["resonant_drive"]["amplification"] > 1
    for name in ("wing_mass_bode", "servo_step", "resonant_drive"):
        assert (out / "figures" / f"{name}.png").exists()
