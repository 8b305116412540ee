"""Fault tests of issue #9: a report killed at any moment leaves a complete old or
new report, and the next run repairs what it left; solver failures are
inconclusive; unwritable outputs fail before any computing.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from factories import shipped

from certify.cli import main
from certify.report import files as files_module
from certify.report.files import OutputError, atomic_folder, recover_folder

PROBLEM = shipped("acc2004-table1-x-F0")


def report_state(folder: Path) -> str:
    """"absent", "complete" (certificate.json and the pages), or "partial"."""
    if not folder.exists():
        return "absent"
    names = {p.name for p in folder.iterdir()}
    needed = {"certificate.json", "index.md", "index.html"}
    if needed <= names:
        json.loads((folder / "certificate.json").read_text())
        return "complete"
    return "partial"


def leftovers(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith("."))


def fork_and_crash(target: Path, files: dict[str, bytes], crash_on_call: int) -> None:
    """Run :func:`atomic_folder` in a child that dies (``os._exit``) at the
    ``crash_on_call``-th :func:`os.replace`, the exchange unavailable."""
    pid = os.fork()
    if pid == 0:  # the child: never returns
        calls = [0]
        real = os.replace

        def dying(a, b):  # type: ignore[no-untyped-def]
            calls[0] += 1
            if calls[0] == crash_on_call:
                os._exit(9)
            real(a, b)

        files_module.exchange = lambda a, b: False  # type: ignore[assignment]
        os.replace = dying  # type: ignore[assignment]
        try:
            atomic_folder(target, files)
        finally:
            os._exit(0)
    os.waitpid(pid, 0)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
@pytest.mark.parametrize("crash_on_call", [1, 2])
def test_a_swap_cut_between_its_renames_is_repaired_by_the_next_run(tmp_path, crash_on_call):
    out = tmp_path / "out"
    target = out / "one"
    old = {"certificate.json": b"{\"old\": 1}", "index.md": b"old", "index.html": b"old"}
    new = {"certificate.json": b"{\"new\": 1}", "index.md": b"new", "index.html": b"new"}
    atomic_folder(target, old)
    fork_and_crash(target, new, crash_on_call)
    # Killed after the old report was renamed aside, before the new one came in:
    # the old one waits under a hidden name, and the next run puts it back.
    recover_folder(target)
    assert (target / "index.md").read_bytes() == b"old"
    assert leftovers(out) == []
    atomic_folder(target, new)
    assert (target / "index.md").read_bytes() == b"new"
    assert leftovers(out) == []


def test_the_folder_never_disappears_with_the_exchange(tmp_path, monkeypatch):
    target = tmp_path / "one"
    atomic_folder(target, {"certificate.json": b"{}", "index.md": b"old"})
    seen = []
    real = files_module.exchange

    def watching(a, b):  # type: ignore[no-untyped-def]
        seen.append(b.exists())
        done = real(a, b)
        seen.append(b.exists())
        return done

    monkeypatch.setattr(files_module, "exchange", watching)
    atomic_folder(target, {"certificate.json": b"{}", "index.md": b"new"})
    assert seen == [True, True]
    assert (target / "index.md").read_bytes() == b"new"


@pytest.mark.slow
def test_sigkill_during_report_leaves_a_complete_old_or_new_report(tmp_path):
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "certify", "report", str(PROBLEM), "-o", str(out), "-q"]
    env = {**os.environ, "SOURCE_DATE_EPOCH": "1700000000"}
    assert subprocess.run(argv, env=env, capture_output=True).returncode == 0
    folder = out / PROBLEM.stem
    first = (folder / "certificate.json").read_bytes()
    for delay in (0.3, 0.9, 1.6, 2.4, 3.5):
        proc = subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        assert report_state(folder) == "complete", delay
    # The next run repairs whatever the kills left and writes the same report.
    assert subprocess.run(argv, env=env, capture_output=True).returncode == 0
    assert (folder / "certificate.json").read_bytes() == first
    assert leftovers(out) == []


def test_unwritable_output_fails_before_computing(tmp_path, capsys, monkeypatch):
    # the command's own name for it, imported first: patching certify.check before the
    # command's first import would leave the patch bound there for later tests
    import certify.cli.check as check_command

    def never(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise AssertionError("computed before checking the outputs")

    monkeypatch.setattr(check_command, "design_check", never)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for option in ("--json", "--junit", "--summary"):
        code = main(["check", str(PROBLEM), option, str(fifo)])
        out, err = capsys.readouterr()
        assert (code, out) == (2, "")
        assert err == (f"error: {option} {fifo}: is not a regular file (a FIFO, a device or a "
                       "dangling link); name a file\n")


def test_report_into_a_read_only_folder_fails_before_computing(tmp_path, capsys, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro", "tmpfs", str(ro)],
                             capture_output=True).returncode == 0
    if not mounted:
        pytest.skip("cannot mount a read-only file system here")
    try:
        monkeypatch.setattr("certify.report.writer.build_report",
                            lambda *a, **k: pytest.fail("computed before checking -o"))
        code = main(["report", str(PROBLEM), "-o", str(ro / "out")])
        out, err = capsys.readouterr()
        assert (code, out) == (2, "")
        assert err.startswith(f"error: -o {ro / 'out'}: {ro} is not writable")
    finally:
        subprocess.run(["umount", str(ro)], capture_output=True)


def test_a_failed_write_is_one_error_line_and_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "c.json"
    target.write_text("old")

    def full(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", lambda a, b: full(None))
    with pytest.raises(OutputError, match=r"No space left on device\); the previous file"):
        files_module.atomic_write(target, b"new")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["c.json"]


@pytest.mark.parametrize("stem", [".", "..", ".hidden"])
def test_report_folder_names_must_be_plain(tmp_path, capsys, stem):
    path = tmp_path / f"{stem}.toml"
    path.write_bytes(PROBLEM.read_bytes())
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    code = main(["report", str(path), "-o", str(out)])
    _, err = capsys.readouterr()
    assert code == 2 and "is not a plain folder name" in err
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
