"""Start-up: what ``import cellact``, ``cellact --help`` and ``cellact validate`` load.

Each case runs in a fresh interpreter (the test process has imported everything already)
and reads ``sys.modules`` at the end. Times are not asserted here: they live in
``benchmarks/startup.py``. Also here: the units registry's disk cache, which makes
``validate`` fast, falls back to no cache when it cannot be used.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

#: Packages that only some commands need, none of them ``--help`` or ``validate``.
HEAVY = ("scipy", "sympy", "matplotlib", "xarray", "dask", "distributed", "control", "zarr",
         "SALib")

# Runs CODE (``import ...``, or ``main()`` with ARGS as the command line) and writes a JSON
# report to OUT: every module loaded, and each heavy module that cellact code imported itself,
# with the cellact module that did. The watcher only observes: its find_spec returns None, so
# every import proceeds as usual.
_PROBE = """
import json, sys
out, code, *args = sys.argv[1:]
watched = set(WATCHED)
imported_by = {}

class Watch:
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in watched and name not in imported_by:
            frame = sys._getframe(1)
            while frame and frame.f_globals.get("__name__", "").startswith("importlib"):
                frame = frame.f_back
            importer = frame.f_globals.get("__name__", "") if frame else ""
            if importer.startswith("cellact"):
                imported_by[name] = importer
        return None

sys.meta_path.insert(0, Watch())
sys.argv = ["cellact", *args]
status = 0
try:
    exec(code)
except SystemExit as exc:
    status = exc.code
with open(out, "w") as f:
    json.dump({"status": status, "modules": sorted(sys.modules), "imported_by": imported_by}, f)
"""


def _probe(tmp_path: Path, code: str, *args: str) -> dict:
    """Run ``code`` in a fresh interpreter: its exit status and the modules it loaded."""
    out = tmp_path / "probe.json"
    probe = f"WATCHED = {HEAVY + ('pint', 'numpy')!r}\n{_PROBE}"
    done = subprocess.run([sys.executable, "-c", probe, str(out), code, *args],
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "COLUMNS": "120"})
    assert done.returncode == 0, done.stderr
    report = json.loads(out.read_text())
    report["modules"] = set(report["modules"])
    return report


def _assert_none_loaded(report: dict, packages: tuple[str, ...],
                        allowed: set[str] | frozenset[str] = frozenset()) -> None:
    """No module of ``packages`` is loaded, but those in ``allowed``."""
    loaded = {m for m in report["modules"] - allowed if m.partition(".")[0] in packages}
    entries = {m: by for m, by in report["imported_by"].items() if m in loaded}
    assert not loaded, (f"{len(loaded)} modules of {sorted({m.partition('.')[0] for m in loaded})}"
                        f" loaded; cellact imports {entries or 'none of them itself'}")


CLI = "from cellact.cli import main; main()"


def _pint_alone(tmp_path: Path) -> set[str]:
    # validate reads quantities, so it needs pint; and pint 0.25 itself imports dask.base and
    # the top of scipy when they are installed: what pint loads alone is allowed.
    return _probe(tmp_path, "import pint; pint.UnitRegistry()")["modules"]


def test_import_cellact_loads_no_dependency(tmp_path):
    _assert_none_loaded(_probe(tmp_path, "import cellact"), (*HEAVY, "pint", "numpy"))


def test_import_cli_loads_no_heavy_package(tmp_path):
    _assert_none_loaded(_probe(tmp_path, "import cellact.cli"), (*HEAVY, "pint"))


def test_help_loads_no_heavy_package(tmp_path):
    report = _probe(tmp_path, CLI, "--help")
    assert report["status"] == 0
    _assert_none_loaded(report, (*HEAVY, "pint"))
    assert not any(m.startswith(("cellact.statics", "cellact.analysis", "cellact.dynamics",
                                 "cellact.plots", "cellact.report")) for m in report["modules"])


def test_validate_loads_nothing_heavy_beyond_pint(tmp_path):
    report = _probe(tmp_path, CLI, "validate")
    assert report["status"] == 0
    _assert_none_loaded(report, HEAVY, allowed=_pint_alone(tmp_path))


def test_validate_json_loads_nothing_heavy_beyond_pint(tmp_path):
    report = _probe(tmp_path, CLI, "validate", "three_layer", "--json")
    assert report["status"] == 0
    _assert_none_loaded(report, HEAVY, allowed=_pint_alone(tmp_path))


# --- the units registry's disk cache -----------------------------------------------------------

@pytest.fixture
def fresh_registry():
    """A units registry built anew in the test, and again for the tests after it."""
    from cellact.units import _registry

    _registry.cache_clear()
    yield _registry
    _registry.cache_clear()


def _cache_home(monkeypatch, folder: Path) -> None:
    """Point pint's ":auto:" cache folder into ``folder`` (XDG_CACHE_HOME, on Linux)."""
    import platformdirs

    monkeypatch.setenv("XDG_CACHE_HOME", str(folder))
    # on Linux the user cache follows XDG_CACHE_HOME (cellact's CI and machines)
    assert str(platformdirs.user_cache_path("pint", appauthor=False)).startswith(str(folder))


def _reads_quantities() -> None:
    from cellact.units import format_quantity, parse_quantity

    assert parse_quantity("12 N/mm", "stiffness", "k") == pytest.approx(12e3, rel=1e-15)
    assert parse_quantity("80 micron", "small_length", "t") == pytest.approx(80e-6, rel=1e-15)
    assert format_quantity(0.1396263401595464, "angle") == "8 deg"


def test_registry_is_cached_on_disk(tmp_path, monkeypatch, fresh_registry):
    _cache_home(monkeypatch, tmp_path)
    _reads_quantities()
    assert fresh_registry().cache_folder == tmp_path / "pint"
    assert list((tmp_path / "pint").glob("*.pickle"))
    fresh_registry.cache_clear()  # the second registry is read from the cache
    _reads_quantities()
    assert fresh_registry().cache_folder == tmp_path / "pint"


def test_registry_without_a_reachable_cache_folder(tmp_path, monkeypatch, fresh_registry):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    _cache_home(monkeypatch, blocker / "cache")  # mkdir fails: its parent is a file
    _reads_quantities()
    assert fresh_registry().cache_folder is None


def test_registry_when_the_cache_cannot_be_written(tmp_path, monkeypatch, fresh_registry):
    # A read-only folder as seen by a user other than root (CI runs as root, whom
    # permission bits do not stop): every write is refused.
    import flexcache

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    _cache_home(monkeypatch, tmp_path)
    monkeypatch.setattr(flexcache.DiskCache, "rawsave", refuse)
    _reads_quantities()
    assert fresh_registry().cache_folder is None


def test_registry_with_a_truncated_cache_file(tmp_path, monkeypatch, fresh_registry):
    # As left by a process killed while writing it, or read while another one writes it.
    _cache_home(monkeypatch, tmp_path)
    fresh_registry()
    pickles = list((tmp_path / "pint").glob("*.pickle"))
    assert pickles
    for path in pickles:
        path.write_bytes(path.read_bytes()[:100])
    fresh_registry.cache_clear()
    _reads_quantities()
    assert fresh_registry().cache_folder is None


def _validate_in(cache: Path, tmp_path: Path, *args: str) -> tuple[dict, str]:
    """``cellact validate --json ARGS`` in a fresh interpreter whose user cache is ``cache``:
    the probe report and what it printed."""
    out = tmp_path / "printed.json"
    code = (f"import os, contextlib\nos.environ['XDG_CACHE_HOME'] = {str(cache)!r}\n"
            f"with open({str(out)!r}, 'w') as f, contextlib.redirect_stdout(f):\n"
            "    from cellact.cli import main\n    main()\n")
    report = _probe(tmp_path, code, "validate", "--json", *args)
    return report, out.read_text()


def test_known_conversions_need_no_pint(tmp_path):
    """The first run converts with pint and remembers the factors; a second run with the
    same units reads and shows every quantity without importing pint, to the same floats."""
    cache = tmp_path / "cache"
    first, printed_first = _validate_in(cache, tmp_path, "three_layer")
    assert "pint" in first["modules"]
    saved = list((cache / "cellact").glob("conversions-*.json"))
    assert len(saved) == 1 and json.loads(saved[0].read_text())
    second, printed_second = _validate_in(cache, tmp_path, "three_layer")
    assert "pint" not in second["modules"]
    assert printed_second == printed_first  # the same SI floats, to the last digit


def test_a_corrupt_conversion_cache_is_ignored(tmp_path):
    cache = tmp_path / "cache"
    _validate_in(cache, tmp_path)
    saved = next((cache / "cellact").glob("conversions-*.json"))
    saved.write_text('{"N/mm|N/m": "not a number"')  # cut short, and of the wrong type
    report, printed = _validate_in(cache, tmp_path)
    assert report["status"] in (0, None) and json.loads(printed)["layers"][1]["k_x"] == 12000.0
    assert json.loads(saved.read_text())["N/mm|N/m"] == 1000.0  # rewritten whole
