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



class SimulationError(CertifyError, ValueError):
    """A simulation setting, policy name or set-point is not what the simulator expects.

    The message names the setting and what was expected and found, e.g.
    ``simulation setting sample_time must be a finite number > 0 for semantics
    'sampled', got -1.0``.
    """


class NumericalError(CertifyError, ArithmeticError):
    """A computed coefficient overflowed or is NaN: nothing can be certified from it
    (the answer is inconclusive)."""


class GeometryError(CertifyError, ValueError):
    """A cable layout the exact conditions do not cover (points off one plane, a
    centre of mass off the platform's plane, no unique tensions).  ``field`` is
    the problem-file field at fault (``robot.base``, ``robot.platform``,
    ``robot.center_of_mass`` or ``robot``); the problem reader turns the error into
    a :class:`ProblemError` naming the file and that field."""

    def __init__(self, message: str, field: str = "robot") -> None:
        super().__init__(message)
        self.field = field
