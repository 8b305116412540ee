"""certify: certified set-point workspaces of a cable-suspended robot.

The pipeline, one module per step, data flowing one way::

    problem  ->  bounds  ->  region  ->  queries  ->  report / cli

``problem`` reads and validates a TOML problem file into immutable objects,
``robot`` holds the geometry and statics, ``bounds`` the state bounds of each
certification method, ``region`` turns them into the certified union of
polytopes, ``queries`` answers a designer's questions about it.
"""

from certify.errors import CertifyError, ProblemError, RegionSyntaxError
from certify.status import Status

__version__ = "0.1.0"

__all__ = ["CertifyError", "ProblemError", "RegionSyntaxError", "Status", "__version__"]
