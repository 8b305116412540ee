"""certify: certified set-point workspaces of a cable-suspended robot.

The pipeline, each step importing only the steps before it::

    problem -> bounds -> conditions -> sets -> workspace -> queries -> check / report / cli

``problem`` reads and validates a TOML problem file into immutable objects
(``shapes`` for task regions, ``inputs`` for the field checks), ``robot``
holds the geometry and statics, ``bounds`` the state bounds of each
certification method, ``conditions`` turns states into tension inequalities,
``sets`` holds the certified set of each motion kind (intervals, polygons,
x-y-z pieces by slices), ``workspace.certified_set`` builds the right one,
``queries`` answers a designer's questions about any of them, and ``check``,
``metrics``, ``baseline``, ``report`` and ``cli`` present the answers.
``simulate`` runs the closed loop independently of the bounds, to validate
them.  ``vocabulary`` holds the closed vocabularies (statuses, methods,
switching and motion kinds), ``errors`` the exception hierarchy.
"""

from certify.errors import CertifyError, ProblemError, RegionSyntaxError
from certify.vocabulary import Status

__version__ = "0.1.0"

__all__ = ["CertifyError", "ProblemError", "RegionSyntaxError", "Status", "__version__"]
