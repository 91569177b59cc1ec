"""The report of each built-in design in a real browser: headless Chromium, driven by
Selenium's WebDriver and the DevTools protocol.

For each report: no console errors; no horizontal overflow of the page at a 390 px phone
viewport (device emulation, with the page's viewport tag honoured) nor at 1400 px; and a
printed PDF, on A4 and on Letter, with more than one page, every figure's and every
table's caption, and page numbers, while the print styles keep figures whole and
headings with what follows.

Needs Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs them) and the
``test`` extra (selenium, pypdf). Without them the test skips, saying what is missing;
in CI (the environment variable ``CI`` set) it fails instead.
"""

from __future__ import annotations

import base64
import io
import os
import re
import shutil
import time

import pytest

from cellact import designs
from report_builds import reports

PHONE, DESKTOP = 390, 1400
#: Paper sizes for Page.printToPDF, inches.
PAPERS = {"A4": (8.27, 11.69), "Letter": (8.5, 11.0)}


def _missing() -> list[str]:
    missing = [f"the {exe} executable" for exe in ("chromium", "chromedriver")
               if shutil.which(exe) is None]
    for module in ("selenium", "pypdf"):
        try:
            __import__(module)
        except ImportError:
            missing.append(f"the Python package {module} (pip install -e '.[test]')")
    return missing


def _require_browser() -> None:
    missing = _missing()
    if not missing:
        return
    why = ("the browser test needs " + ", ".join(missing)
           + " (apt-get install -y chromium chromium-driver)")
    if os.environ.get("CI"):
        pytest.fail(f"in CI {why}", pytrace=False)
    pytest.skip(why)


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium for all the reports."""
    _require_browser()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")  # type: ignore[assignment]
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--hide-scrollbars", "--allow-file-access-from-files"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=options,
                              service=Service(executable_path=shutil.which("chromedriver")))
    yield driver
    driver.quit()


def _overflow(driver, width: int) -> tuple[int, list[str]]:  # noqa: ANN001
    """The page's scroll width at ``width`` px, and what sticks out past it."""
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
        "width": width, "height": 844 if width == PHONE else 900, "deviceScaleFactor": 1,
        "mobile": width == PHONE})
    driver.execute_script("return document.body.offsetHeight")  # lay out again
    scroll = driver.execute_script("return document.documentElement.scrollWidth")
    culprits = driver.execute_script("""
        const w = document.documentElement.clientWidth, out = [];
        for (const e of document.querySelectorAll('body *')) {
          const r = e.getBoundingClientRect();
          if (r.right > w + 1 && !e.closest('.scroll, pre'))
            out.push(e.tagName + '.' + e.className + ' ' + Math.round(r.right));
          if (out.length > 5) break;
        }
        return out;""")
    return scroll, culprits


def _pdf_text(driver, paper: str) -> tuple[int, str]:  # noqa: ANN001
    from pypdf import PdfReader

    width, height = PAPERS[paper]
    pdf = driver.execute_cdp_cmd("Page.printToPDF", {
        "paperWidth": width, "paperHeight": height, "printBackground": True,
        "marginTop": 0, "marginBottom": 0, "marginLeft": 0, "marginRight": 0})
    reader = PdfReader(io.BytesIO(base64.b64decode(pdf["data"])))
    return len(reader.pages), "\n".join(page.extract_text() or "" for page in reader.pages)


@pytest.mark.parametrize("name", designs.names())
def test_report_in_chromium(browser, name):
    folder = reports()[name]
    start = time.perf_counter()
    browser.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    browser.get((folder / "index.html").resolve().as_uri())
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == [], errors

    # a phone: the viewport tag makes the layout 390 px wide, and nothing overflows it
    scroll, culprits = _overflow(browser, PHONE)
    assert browser.execute_script("return window.innerWidth") == PHONE
    assert scroll <= PHONE, culprits
    text_px = browser.execute_script(
        "return parseFloat(getComputedStyle(document.querySelector('p')).fontSize)")
    assert text_px >= 14  # readable without zooming
    scroll, culprits = _overflow(browser, DESKTOP)
    assert scroll <= DESKTOP, culprits
    browser.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})

    # the print styles: figures and table rows whole, headings kept with what follows
    browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
    styles = browser.execute_script("""
        const s = (q, p) => [...document.querySelectorAll(q)].map(e => getComputedStyle(e)[p]);
        return {figure: s('figure', 'breakInside'), tr: s('tr', 'breakInside'),
                h: s('h2, h3', 'breakAfter'),
                figures: [...document.querySelectorAll('figcaption')].map(e => e.innerText),
                tables: [...document.querySelectorAll('.table > .caption')].map(e => e.innerText)
               };""")
    browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})
    assert styles["figures"], "no figure in the report"
    assert set(styles["figure"]) == {"avoid"} and set(styles["tr"]) == {"avoid"}
    assert set(styles["h"]) == {"avoid"}
    summary_figures = (folder / "summary.json").read_text().count('"png"')
    assert len(styles["figures"]) == summary_figures

    # printed on A4 and on Letter: every figure's and table's caption, and page numbers
    for paper in PAPERS:
        pages, text = _pdf_text(browser, paper)
        assert pages > 1
        flat = re.sub(r"\s+", " ", text)
        for k in range(1, len(styles["figures"]) + 1):
            assert f"Figure {k}." in flat, (paper, k)
        for k in range(1, len(styles["tables"]) + 1):
            assert f"Table {k}." in flat, (paper, k)
        assert f"page {pages} of {pages}" in flat, paper
    print(f"{name}: {time.perf_counter() - start:.1f} s in the browser; reports built in "
          f"{getattr(reports, 'seconds', 0):.0f} s")
