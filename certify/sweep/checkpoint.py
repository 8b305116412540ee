"""Checkpoints: each finished chunk of a sweep, kept beside the output until it is written.

The folder ``OUT.parts/`` holds ``manifest.json`` (the key below) and one
``chunk-NNNNNN.pkl`` per finished chunk, each written to a temporary name and
renamed, so a kill leaves whole chunks or none.  A run with ``--resume`` reuses
the chunks of a folder whose key matches; the key hashes the sweep file, the
base problem file, the chunking and the code (every source file of the
package), so a checkpoint from another sweep or another version of certify is
never reused.  The folder is removed once the output is written.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

MANIFEST = "manifest.json"


@cache
def code_digest() -> str:
    """SHA-256 over the package's source files (path and bytes, in sorted order)."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def checkpoint_key(sweep_digest: str, chunk_size: int, designs: int) -> str:
    """What a checkpoint folder must match to be reused: the sweep and problem files,
    the chunking, the package's sources and the versions of the libraries that draw
    the designs and store the tables."""
    import numpy
    import pandas
    import scipy

    libraries = f"numpy {numpy.__version__}, scipy {scipy.__version__}, pandas " \
                f"{pandas.__version__}"
    text = f"{sweep_digest}:{chunk_size}:{designs}:{code_digest()}:{libraries}"
    return hashlib.sha256(text.encode()).hexdigest()


def check_parts_folder(output: Path) -> None:
    """Refuse, before computing, an ``OUT.parts`` that is not a checkpoint folder of
    certify's (a file, or a folder without its manifest): it is never removed."""
    from certify.report.files import OutputError

    folder = parts_folder(output)
    if folder.exists() or folder.is_symlink():
        if not folder.is_dir() or not (folder / MANIFEST).is_file():
            raise OutputError(f"-o {output}: {folder} exists and is not a certify checkpoint "
                              "folder; move it away or choose another -o")


def parts_folder(output: Path) -> Path:
    """The checkpoint folder of ``output``."""
    return output.with_name(output.name + ".parts")


@dataclass(frozen=True)
class Checkpoints:
    """The checkpoint folder of one sweep run."""

    folder: Path
    key: str

    @classmethod
    def open(cls, output: Path, key: str, resume: bool) -> tuple[Checkpoints, str | None]:
        """The folder for this run, and a note when existing checkpoints are not reused.

        Without ``resume`` any earlier folder is discarded.  With it, a folder
        whose key differs is discarded too, and the note says why.
        """
        folder = parts_folder(output)
        note = None
        if folder.exists():
            previous = _read_key(folder)
            if not resume:
                shutil.rmtree(folder)
            elif previous != key:
                note = (f"{folder}: checkpoints from a different sweep file, problem file or "
                        "version of certify; computing every chunk again")
                shutil.rmtree(folder)
        elif resume:
            note = f"{folder}: no checkpoints to resume from; computing every chunk"
        folder.mkdir(parents=True, exist_ok=True)
        (folder / MANIFEST).write_text(json.dumps({"key": key}) + "\n")
        return cls(folder, key), note

    def path(self, index: int) -> Path:
        return self.folder / f"chunk-{index:06d}.pkl"

    def finished(self) -> set[int]:
        """The chunks already on disk."""
        out = set()
        for p in self.folder.glob("chunk-*.pkl"):
            stem = p.stem.removeprefix("chunk-")
            if stem.isdigit():
                out.add(int(stem))
        return out

    def save(self, index: int, table: pd.DataFrame) -> None:
        """Store a finished chunk (atomically: a whole file or none)."""
        target = self.path(index)
        tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
        table.to_pickle(tmp)
        os.replace(tmp, target)

    def load(self, index: int) -> pd.DataFrame | None:
        """A stored chunk; None when it cannot be read (it is then computed again)."""
        import pandas as pd

        try:
            table = pd.read_pickle(self.path(index))
        except Exception:  # a damaged file, whatever unpickling raises: recompute it
            return None
        return table if isinstance(table, pd.DataFrame) else None

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def _read_key(folder: Path) -> str | None:
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    key = data.get("key") if isinstance(data, dict) else None
    return key if isinstance(key, str) else None
