"""What every subcommand shares: exit codes and the error-raising parser."""

from __future__ import annotations

import argparse
from enum import IntEnum

from certify.errors import CertifyError
from certify.vocabulary import Status


class ExitCode(IntEnum):
    """Process exit status, after pytest's ``ExitCode``."""

    OK = 0
    FAILED = 1
    USAGE_ERROR = 2
    INCONCLUSIVE = 3
    #: Ctrl-C (128 + SIGINT, as a shell reports it): a sweep keeps its finished chunks.
    INTERRUPTED = 130


class Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one ``error:`` line and exit 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise CertifyError(f"{self.prog}: {message} (see {self.prog} --help)")


def exit_for(status: Status) -> ExitCode:
    """0 for certified, 3 for inconclusive, 1 for any other definite answer."""
    if status is Status.CERTIFIED:
        return ExitCode.OK
    if status is Status.INCONCLUSIVE:
        return ExitCode.INCONCLUSIVE
    return ExitCode.FAILED
