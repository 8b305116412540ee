"""Package exceptions.  Each subclasses the built-in it refines."""

from __future__ import annotations


class CertifyError(Exception):
    """Base class of every error certify raises on purpose."""


class ProblemError(CertifyError, ValueError):
    """A problem file, or a value in it, is not what certify expects.

    The message names the file, the field, what was expected and what was
    found, e.g. ``problems/x.toml: robot.mass must be > 0, got -3``.
    """


class RegionSyntaxError(CertifyError, ValueError):
    """A region or point given on the command line cannot be parsed."""


class SolverError(CertifyError, RuntimeError):
    """An optimisation backend raised instead of returning a status."""
