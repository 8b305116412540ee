"""Safe output: a file or a report folder is either the previous one or the new
one, never half-written, never absent once it existed, and nothing certify did
not write is ever removed.

- Every target is checked before anything is computed
  (:func:`check_file_target`, :func:`check_folder_target`): a folder where a
  file goes, a FIFO or a device node, a read-only or missing parent, a report
  folder whose name is not a plain name (:func:`check_folder_name`) are
  refused with one :class:`OutputError` (exit status 2).
- A file is written to a temporary file beside it and renamed over it
  (:func:`os.replace`, atomic on POSIX and Windows).
- A report folder is filled under a temporary name beside it, then
  *exchanged* with the previous one in one atomic step (Linux
  ``renameat2(RENAME_EXCHANGE)``), so the folder never disappears, even for a
  concurrent reader; where the exchange is not available the previous folder
  is first renamed to ``.<name>.previous``, and a run killed between the two
  renames is repaired by the next one (:func:`recover_folder`).
- An existing folder is replaced only when it is a certify report (it holds
  ``certificate.json`` and only the kinds of file a report writes).
"""

from __future__ import annotations

import ctypes
import os
import shutil
import stat
import tempfile
from collections.abc import Mapping
from pathlib import Path

from certify.errors import CertifyError

#: The files a report folder holds: these names, and figures (SVG; earlier reports
#: also had each figure as PNG, and their folders are still ones certify wrote).
REPORT_FILES = frozenset({"index.md", "index.html", "certificate.json"})
REPORT_SUFFIXES = (".png", ".svg")


class OutputError(CertifyError, OSError):
    """An output path cannot be written (a folder where a file goes, a FIFO, a
    read-only file system, a name that is not a plain folder name, ...)."""


def _nearest_existing(path: Path) -> Path:
    for p in (path, *path.parents):
        if p.exists():
            return p
    return Path(".")


def _probe_writable(option: str, path: Path, folder: Path) -> None:
    """Create and remove a temporary file in ``folder``: the only sure test that a
    file can be written there (permissions, read-only mounts, quotas)."""
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".certify-probe.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(f"{option} {path}: {folder} is not writable "
                          f"({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)


def check_file_target(option: str, path: Path) -> None:
    """Fail early, before any computing, when ``path`` cannot become a regular file."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{option} {path}: is a folder, expected a file name")
    if path.exists() or path.is_symlink():
        mode = os.stat(path).st_mode if path.exists() else 0
        if not stat.S_ISREG(mode):
            raise OutputError(f"{option} {path}: is not a regular file (a FIFO, a device or a "
                              "dangling link); name a file")
    for parent in path.parents:
        if parent.exists() and not parent.is_dir():
            raise OutputError(f"{option} {path}: {parent} is a file, expected a folder")
    _probe_writable(option, path, _nearest_existing(path.parent))


def check_folder_target(option: str, path: Path) -> None:
    """Fail early when ``path`` cannot become (or hold) report folders."""
    path = Path(path)
    for p in (path, *path.parents):
        if p.exists() and not p.is_dir():
            raise OutputError(f"{option} {path}: {p} is a file, expected a folder")
    _probe_writable(option, path, _nearest_existing(path))


def check_folder_name(name: str, source: str) -> None:
    """A report folder's name must be a plain name: not empty, not ``.`` or ``..``,
    no separator, not hidden (hidden names are certify's temporary folders)."""
    if (not name or name in (".", "..") or name.startswith(".")
            or any(c in name for c in "/\\\0")):
        raise OutputError(f"{source}: its report folder would be named {name!r}, which is not "
                          "a plain folder name; rename the file")


def _is_report_file(name: str) -> bool:
    return name in REPORT_FILES or name.endswith(REPORT_SUFFIXES)


def check_replaceable(path: Path) -> None:
    """An existing folder is replaced only when it is a certify report."""
    if not path.exists():
        return
    if not path.is_dir():
        raise OutputError(f"{path}: exists and is not a folder; move it away")
    names = [p.name for p in path.iterdir()]
    foreign = sorted(n for n in names if not _is_report_file(n))
    if "certificate.json" not in names or foreign:
        what = (f"holds files a report does not write ({', '.join(foreign[:3])})" if foreign
                else "is not a certify report (no certificate.json)")
        raise OutputError(f"{path}: {what}; move it away or choose another -o")


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename; any failure
    is one :class:`OutputError` and leaves the previous file intact."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(f"{path}: cannot be written ({exc.strerror or exc})") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise OutputError(f"{path}: cannot be written ({exc.strerror or exc}); the previous "
                          "file is intact") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _previous(path: Path) -> Path:
    return path.parent / f".{path.name}.previous"


def recover_folder(path: Path) -> None:
    """Repair what a killed run left beside ``path``: restore the previous report
    when the swap was cut between its two renames, drop the temporary folders."""
    previous = _previous(path)
    if previous.is_dir():
        if path.exists():
            shutil.rmtree(previous, ignore_errors=True)
        else:
            os.replace(previous, path)
    for leftover in path.parent.glob(f".{path.name}.*.tmp"):
        if leftover.is_dir():
            shutil.rmtree(leftover, ignore_errors=True)


def exchange(a: Path, b: Path) -> bool:
    """Swap the names ``a`` and ``b`` in one atomic step (Linux renameat2 with
    RENAME_EXCHANGE); False where the system does not offer it."""
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (22, 38, 95):   # EINVAL, ENOSYS, EOPNOTSUPP: not on this file system
        return False
    raise OSError(err, os.strerror(err), str(b))


def atomic_folder(path: Path, files: Mapping[str, bytes]) -> None:
    """Replace the report folder ``path`` by one holding exactly ``files``
    (name → bytes).  Any failure is one :class:`OutputError`, the previous folder
    intact."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        recover_folder(path)
        check_replaceable(path)
        tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"))
    except OSError as exc:
        raise OutputError(f"{path}: cannot be written ({exc.strerror or exc})") from None
    try:
        for name, data in files.items():
            target = tmp / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
            os.chmod(target, 0o644)
        os.chmod(tmp, 0o755)
        if not path.exists():
            os.replace(tmp, path)
        elif exchange(tmp, path):
            shutil.rmtree(tmp, ignore_errors=True)   # now the previous report
        else:
            previous = _previous(path)
            os.replace(path, previous)
            os.replace(tmp, path)
            shutil.rmtree(previous, ignore_errors=True)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        recover_folder(path)
        raise OutputError(f"{path}: cannot be written ({exc.strerror or exc}); the previous "
                          "report is intact") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        recover_folder(path)
        raise
