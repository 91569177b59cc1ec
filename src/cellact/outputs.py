"""Every file a command writes, as one transaction.

A command declares all its targets first, before any work: each is checked at once (its
folder exists and is writable, it is not one of the command's inputs, not an existing
file unless ``force``, not another target). What the command computes is written to
temporary files beside the targets (``.NAME.cellact-XXXXXXXX.SUFFIX``, in the target's
folder, so that the final move is a rename on one filesystem); :meth:`Outputs.commit`
moves them all into place with :func:`os.replace` at the end. On any failure, before or
during the commit, the temporaries are removed, targets already moved are put back as
they were, and nothing is left.

Three kinds of target:

- a **file** (``-o out.csv``, ``--figure f.png``, ``-o new.toml``);
- a **store**: the result of a sweep or a sample, a ``.nc`` file or a ``.zarr`` folder.
  The library writes it to :attr:`Target.temp`; an existing ``.zarr`` is replaced only
  when it is a cellact result (:func:`cellact.backends.is_cellact_result`) and ``force``;
- a **report folder** (``report -o DIR``). cellact leaves a marker file,
  :data:`REPORT_MARKER`, holding the SHA-256 of every file it wrote there. An existing
  folder is replaced only when it is empty, or when it holds exactly the files of its
  marker, unchanged. Otherwise it is refused; with ``force`` the new report is written
  over the files of the earlier one, and the files cellact did not write are kept: none is
  ever deleted or replaced, even with ``force``.

>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> with Outputs() as tx:
...     t = tx.file(folder / "a.txt", "-o", (".txt",))
...     tx.write_text(t, "hello")
>>> (folder / "a.txt").read_text()
'hello'
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import uuid
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any, Literal

from cellact.errors import BackendError

__all__ = ["Outputs", "Target", "replace_with_backup", "REPORT_MARKER", "FIGURE_SUFFIXES",
           "STORE_SUFFIXES", "report_files"]

#: The marker file a report leaves in its folder: ``{"files": {relative path: sha256}}``.
REPORT_MARKER = ".cellact-report.json"
#: The file names of a figure.
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
#: The result of a sweep or a sample.
STORE_SUFFIXES = (".nc", ".zarr")
#: Files every report writes (checked before any work when a folder is merged into).
_REPORT_NAMES = ("index.html", "summary.json")
_SUFFIX_NAMES = {".nc": ".nc (NetCDF)", ".zarr": ".zarr (Zarr)"}

Kind = Literal["file", "store", "folder"]


def replace_with_backup(temp: Path, path: Path, backup: Path) -> Path | None:
    """Move ``temp`` onto ``path``. An existing ``path`` is first moved to ``backup``, and
    put back when the move fails; returns ``backup`` when it was used, else ``None``."""
    old = None
    if os.path.lexists(path):
        old = backup
        os.replace(path, old)
    try:
        os.replace(temp, path)
    except BaseException:
        if old is not None:
            os.replace(old, path)
        raise
    return old


@dataclass(eq=False)
class Target:
    """A declared output: the path as given, the option that named it, its kind, and the
    temporary path beside it that the command writes to."""

    path: Path
    option: str
    kind: Kind
    temp: Path
    #: For a report folder: "new" (absent or empty), "replace" (an earlier report, as
    #: written) or "merge" (``force`` on a folder with files cellact did not write).
    mode: str = "new"
    #: For a report folder: the earlier report's files (relative path -> sha256).
    previous: dict[str, str] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """``-o out.csv``: how the target is named in messages."""
        return f"{self.option} {self.path}"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def report_files(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` (relative POSIX path -> sha256), the marker left out."""
    files = {}
    for path in sorted(folder.rglob("*")):
        if path.is_file() or path.is_symlink():
            rel = path.relative_to(folder).as_posix()
            if rel != REPORT_MARKER:
                files[rel] = _sha256(path) if path.is_file() else "symlink"
    return files


def _read_marker(folder: Path) -> dict[str, str] | None:
    """The files of the marker in ``folder``, or None when it has none that cellact wrote."""
    try:
        data = json.loads((folder / REPORT_MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, dict) or not all(isinstance(k, str) and isinstance(v, str)
                                              for k, v in files.items()):
        return None
    return files


def _same(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and a.samefile(b))
    except OSError:
        return False


def _inside(inner: Path, outer: Path) -> bool:
    try:
        return inner.resolve().is_relative_to(outer.resolve())
    except OSError:
        return False


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


class Outputs:
    """The output transaction of one command.

    Parameters
    ----------
    inputs : iterable of path-like or None
        The command's input files (design file, data file, signal file); no target may be
        one of them (symlinks resolved), nor a report folder hold one.
    force : bool
        Replace existing files (for a report folder: only the files of an earlier report).

    Notes
    -----
    Use it as a context manager: leaving the block normally commits, an exception aborts.
    Declaring a target (:meth:`file`, :meth:`store`, :meth:`folder`) checks it at once
    and raises :class:`~cellact.errors.BackendError` (a user error) naming the option, the
    path and what was expected.
    """

    def __init__(self, inputs: Iterable[str | os.PathLike[str] | None] = (),
                 force: bool = False) -> None:
        self.inputs = [Path(p) for p in inputs if p is not None]
        self.force = force
        self.targets: list[Target] = []
        self._done = False

    # ---- declaring -------------------------------------------------------------------

    def file(self, path: str | os.PathLike[str] | None, option: str,
             suffixes: tuple[str, ...]) -> Target | None:
        """Declare a file target with one of ``suffixes`` (None: no target)."""
        if path is None:
            return None
        target = self._declare(Path(path), option, "file", suffixes)
        if target.path.is_dir():
            raise BackendError(f"{target.label}: is a folder; expected a file name")
        self._check_existing_file(target)
        return target

    def store(self, path: str | os.PathLike[str] | None, option: str) -> Target | None:
        """Declare the result of a sweep or a sample: a ``.nc`` file or a ``.zarr`` folder,
        which the library writes to :attr:`Target.temp`."""
        if path is None:
            return None
        target = self._declare(Path(path), option, "store", STORE_SUFFIXES)
        if target.path.suffix.lower() == ".zarr":
            if os.path.lexists(target.path):
                from cellact.backends import is_cellact_result

                if not is_cellact_result(target.path):
                    raise BackendError(f"{target.label}: exists and is not a cellact result; "
                                       "expected a new path (nothing is ever deleted that "
                                       "cellact did not write)")
                if not self.force:
                    raise BackendError(f"{target.label}: exists already (an earlier cellact "
                                       "result); choose a new name, or --force to replace it")
        else:
            if target.path.is_dir():
                raise BackendError(f"{target.label}: is a folder; expected a file name")
            self._check_existing_file(target)
        return target

    def folder(self, path: str | os.PathLike[str] | None, option: str) -> Target | None:
        """Declare a report folder (see the module docstring for when one is replaced)."""
        if path is None:
            return None
        target = self._declare(Path(path), option, "folder", ())
        for source in self.inputs:
            if source.exists() and _inside(source, target.path):
                raise BackendError(f"{target.label}: holds the input file {source}; the report "
                                   "would replace it; choose another folder")
        target.mode, target.previous = self._folder_state(target)
        return target

    def _folder_state(self, target: Target) -> tuple[str, dict[str, str]]:
        path = target.path
        if not os.path.lexists(path):
            return "new", {}
        if path.is_symlink() or not path.is_dir():
            raise BackendError(f"{target.label}: exists and is not a folder; choose another "
                               "folder")
        marked = _read_marker(path)
        present = report_files(path)
        if marked is None:
            if not present and not any(path.iterdir()):
                return "new", {}
            if not self.force:
                raise BackendError(f"{target.label}: folder is not empty and holds no cellact "
                                   f"report (no {REPORT_MARKER}); choose another folder")
            clash = [n for n in _REPORT_NAMES if os.path.lexists(path / n)]
            if clash:
                raise BackendError(f"{target.label}: holds {clash[0]}, which cellact did not "
                                   "write; it is never replaced, even with --force; choose "
                                   "another folder")
            return "merge", {}
        changed = sorted(n for n, h in marked.items() if n in present and present[n] != h)
        foreign = sorted(n for n in present if n not in marked)
        if not changed and not foreign:
            return "replace", marked
        if not self.force:
            what = (f"{changed[0]} was changed since cellact wrote it" if changed else
                    f"{foreign[0]} was not written by cellact")
            raise BackendError(f"{target.label}: an earlier report, but {what}; choose another "
                               "folder, or --force to write over the report's own files only")
        clash = [n for n in _REPORT_NAMES if n in foreign]
        if clash:
            raise BackendError(f"{target.label}: holds {clash[0]}, which cellact did not "
                               "write; it is never replaced, even with --force; choose "
                               "another folder")
        return "merge", marked

    def _declare(self, path: Path, option: str, kind: Kind,
                 suffixes: tuple[str, ...]) -> Target:
        if self._done:
            raise RuntimeError("this output transaction has ended")
        if not str(path).strip() or path.name in ("", ".", ".."):
            raise BackendError(f"{option} {str(path)!r}: expected a file name")
        if len(os.fsencode(path.name)) > 200 or len(os.fsencode(str(path.absolute()))) > 3000:
            raise BackendError(f"{option} {str(path)[:60]}…: the file name is too long "
                               f"({len(str(path))} characters)")
        if suffixes and path.suffix.lower() not in suffixes:
            shown = [_SUFFIX_NAMES.get(x, x) for x in suffixes]
            names = ", ".join(shown[:-1]) + (" or " if len(shown) > 1 else "") + shown[-1]
            raise BackendError(f"{option} {path}: expected a {names} file name")
        parent = path.absolute().parent
        if not parent.exists():
            raise BackendError(f"{option} {path}: the folder {parent} does not exist")
        if not parent.is_dir():
            raise BackendError(f"{option} {path}: {parent} is a file, not a folder")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise BackendError(f"{option} {path}: the folder {parent} is not writable")
        for source in self.inputs:
            if _same(path, source):
                raise BackendError(f"{option} {path}: is an input of this command; it is "
                                   "never overwritten")
        for other in self.targets:
            if _same(path, other.path) or (other.kind == "folder" and _inside(path, other.path)) \
                    or (kind == "folder" and _inside(other.path, path)):
                raise BackendError(f"{option} {path}: is also {other.label}; expected two "
                                   "different outputs")
        temp = parent / f".{path.name}.cellact-{uuid.uuid4().hex[:8]}{path.suffix}"
        target = Target(path, option, kind, temp)
        self.targets.append(target)
        return target

    def _check_existing_file(self, target: Target) -> None:
        if os.path.lexists(target.path) and not self.force:
            raise BackendError(f"{target.label}: exists already; cellact never overwrites a "
                               "file it did not write (choose a new name, or --force to "
                               "replace it)")

    # ---- writing ---------------------------------------------------------------------

    def write(self, target: Target, func: Callable[[Path], Any]) -> None:
        """Write ``target`` by ``func(temporary path)``."""
        self._check_open(target)
        func(target.temp)

    def write_text(self, target: Target, text: str) -> None:
        """Write text (UTF-8) to ``target``."""
        self.write(target, lambda p: p.write_text(text, encoding="utf-8"))

    def write_bytes(self, target: Target, data: bytes) -> None:
        """Write bytes to ``target``."""
        self.write(target, lambda p: p.write_bytes(data))

    def save_figure(self, target: Target, figure: Any, dpi: int = 120) -> None:
        """Save a matplotlib figure to ``target`` (its format from the suffix)."""
        self.write(target, lambda p: figure.savefig(p, dpi=dpi))

    def folder_path(self, target: Target) -> Path:
        """The temporary folder a report is built in (created on the first call)."""
        self._check_open(target)
        target.temp.mkdir(exist_ok=True)
        return target.temp

    def _check_open(self, target: Target) -> None:
        if self._done or target not in self.targets:
            raise RuntimeError(f"{target.label}: not a target of this open transaction")

    # ---- ending ----------------------------------------------------------------------

    def abort(self) -> None:
        """Remove every temporary file; the targets are left as they were."""
        for target in self.targets:
            if os.path.lexists(target.temp):
                _remove(target.temp)
        self._done = True

    def commit(self) -> None:
        """Move every written target into place; on failure put everything back."""
        if self._done:
            return
        moved: list[tuple[Target, Path | None]] = []  # (target, its earlier content)
        merges: list[Target] = []
        try:
            for target in self.targets:
                if not os.path.lexists(target.temp):
                    continue  # declared, never written
                if target.kind == "folder":
                    self._seal(target)
                    if target.mode == "merge":
                        merges.append(target)
                        continue
                backup = target.path.with_name(f".{target.path.name}.cellact-old-"
                                               f"{uuid.uuid4().hex[:8]}")
                old = replace_with_backup(target.temp, target.path, backup)
                moved.append((target, old))
        except BaseException:
            for target, old in reversed(moved):
                _remove(target.path)
                if old is not None:
                    os.replace(old, target.path)
            self.abort()
            raise
        for _, old in moved:
            if old is not None:
                _remove(old)
        for target in merges:  # --force into a folder cellact does not wholly own
            self._merge(target)
        self.abort()  # nothing is left but the targets

    def _seal(self, target: Target) -> None:
        """Check the folder again (it may have changed while the report was built) and
        write the marker into the new report."""
        files = report_files(target.temp)
        if target.mode != "new" or os.path.lexists(target.path):
            mode, previous = self._folder_state(target)
            if target.mode == "new" and mode != "new":
                raise BackendError(f"{target.label}: appeared while the report was written; "
                                   "choose another folder")
            target.mode, target.previous = mode, previous
        if target.mode == "merge":
            present = report_files(target.path)
            for name in files:
                if name in present and name not in target.previous:
                    raise BackendError(f"{target.label}: holds {name}, which cellact did not "
                                       "write; it is never replaced, even with --force")
        (target.temp / REPORT_MARKER).write_text(
            json.dumps({"written_by": "cellact report", "files": files}, indent=2,
                       sort_keys=True) + "\n", encoding="utf-8")

    def _merge(self, target: Target) -> None:
        """Move the new report's files over the earlier report's, keeping the others."""
        new = report_files(target.temp)
        for name in new:
            dest = target.path / name
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(target.temp / name, dest)
        present = report_files(target.path)
        for name, digest in target.previous.items():  # the earlier report's leftovers
            if name not in new and present.get(name) == digest:
                (target.path / name).unlink()
        os.replace(target.temp / REPORT_MARKER, target.path / REPORT_MARKER)
        _remove(target.temp)

    def __enter__(self) -> Outputs:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.abort()
