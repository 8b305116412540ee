"""Where a report comes from: certify's and its dependencies' versions, and the date.

The date is the one fact allowed to differ between two runs on identical
inputs.  It honours ``SOURCE_DATE_EPOCH`` (the reproducible-builds convention),
which pins it too.
"""

from __future__ import annotations

import os
import platform
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import metadata

from certify.errors import CertifyError

#: Distributions whose versions a report records, in this order.
DEPENDENCIES: tuple[str, ...] = ("numpy", "scipy", "cvxpy", "clarabel", "shapely",
                                 "matplotlib", "jinja2")


@dataclass(frozen=True)
class Provenance:
    """Versions and date of one report run.

    Attributes
    ----------
    versions : tuple of (name, version)
        ``certify``, ``python`` and :data:`DEPENDENCIES`.
    date : str
        UTC, ISO 8601 to the second, e.g. ``2025-01-31T12:00:00Z``.
    """

    versions: tuple[tuple[str, str], ...]
    date: str

    @property
    def certify_version(self) -> str:
        return dict(self.versions)["certify"]

    @property
    def generator(self) -> str:
        return f"certify {self.certify_version}"


def version_of(distribution: str) -> str:
    """The installed version of ``distribution``, or ``"not installed"``."""
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return "not installed"


def versions() -> tuple[tuple[str, str], ...]:
    """``(name, version)`` of certify, Python and every dependency."""
    from certify import __version__

    return (("certify", __version__), ("python", platform.python_version()),
            *((d, version_of(d)) for d in DEPENDENCIES))


def report_date(environ: dict[str, str] | None = None) -> str:
    """Now, or ``SOURCE_DATE_EPOCH`` when set, as UTC ISO 8601."""
    env = os.environ if environ is None else environ
    raw = env.get("SOURCE_DATE_EPOCH")
    if raw is None or raw == "":
        moment = datetime.now(UTC)
    else:
        try:
            moment = datetime.fromtimestamp(int(raw), UTC)
        except (ValueError, OverflowError, OSError):
            raise CertifyError(f"SOURCE_DATE_EPOCH must be a whole number of seconds since "
                               f"1970, got {raw!r}") from None
    return moment.strftime("%Y-%m-%dT%H:%M:%SZ")


def provenance() -> Provenance:
    """The provenance of a run starting now."""
    return Provenance(versions(), report_date())
