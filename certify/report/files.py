"""Atomic output: a file or a folder is either the previous one or the new one,
never half-written.

Files are written to a temporary file beside the target and renamed over it
(:func:`os.replace`, atomic on POSIX and Windows).  A folder is filled under a
temporary name beside the target; the previous folder is then renamed aside,
the new one renamed into place and the old one removed, so an interrupted run
leaves the previous folder (or, between the two renames, its renamed copy)
intact.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path

from certify.errors import CertifyError


class OutputError(CertifyError):
    """An output path cannot be written (a folder where a file goes, or the reverse)."""


def check_file_target(option: str, path: Path) -> None:
    """Fail early, before any computing, when ``path`` cannot become a file."""
    if path.is_dir():
        raise OutputError(f"{option} {path}: is a folder, expected a file name")
    for parent in path.parents:
        if parent.exists() and not parent.is_dir():
            raise OutputError(f"{option} {path}: {parent} is a file, expected a folder")


def check_folder_target(option: str, path: Path) -> None:
    """Fail early when ``path`` cannot become a folder."""
    for p in (path, *path.parents):
        if p.exists() and not p.is_dir():
            raise OutputError(f"{option} {path}: {p} is a file, expected a folder")


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_folder(path: Path, files: Mapping[str, bytes]) -> None:
    """Replace the folder ``path`` by one holding exactly ``files`` (name → bytes)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"))
    old: Path | None = None
    try:
        for name, data in files.items():
            target = tmp / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
            os.chmod(target, 0o644)
        os.chmod(tmp, 0o755)
        if path.exists():
            old = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.",
                                        suffix=".old"))
            os.replace(path, old / "previous")
        os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and (old / "previous").exists() and not path.exists():
            os.replace(old / "previous", path)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
