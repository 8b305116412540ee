"""The ``certify`` command line, one module per subcommand.

Exit status (:class:`ExitCode`): 0 all certified / all requirements hold,
1 a requirement fails or the answer is negative, 2 bad input (nothing is
written), 3 an answer is inconclusive, 130 interrupted (Ctrl-C).
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Sequence

from certify.cli.common import ExitCode
from certify.cli.parsers import build_parser
from certify.errors import CertifyError, NumericalError

__all__ = ["ExitCode", "build_parser", "main"]


def _command(name: str) -> Callable[..., ExitCode]:
    """The function running subcommand ``name``: ``certify.cli.<name>.run``,
    imported only now, so a command loads only what it uses."""
    return importlib.import_module(f"certify.cli.{name}").run  # type: ignore[no-any-return]


#: Options whose values may start with a minus sign ("--point -0.5,0.1").
_SIGNED_VALUES = ("--point", "--region")


def _join_signed_values(argv: Sequence[str]) -> list[str]:
    """argparse takes "-0.5,0.1" for an option; glue such values to their option."""
    out: list[str] = []
    args = list(argv)
    i = 0
    while i < len(args):
        if args[i] in _SIGNED_VALUES and i + 1 < len(args) and args[i + 1].startswith("-"):
            out.append(f"{args[i]}={args[i + 1]}")
            i += 2
        else:
            out.append(args[i])
            i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``certify`` console script."""
    parser = build_parser()
    args = None
    try:
        args = parser.parse_args(_join_signed_values(sys.argv[1:] if argv is None else argv))
        return int(_command(args.command)(args))
    except NumericalError as exc:
        # Out of double precision's reach: nothing is claimed, as for a failed solve.
        print(f"inconclusive: {exc}", file=sys.stderr)
        return int(ExitCode.INCONCLUSIVE)
    except CertifyError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return int(ExitCode.USAGE_ERROR)
    except BrokenPipeError:
        return int(ExitCode.OK)
    except KeyboardInterrupt:
        # a sweep keeps what it finished: say how to go on, no traceback
        print("interrupted" + (f"; finished chunks are kept beside {args.output}: run again "
                               "with --resume to compute only the rest"
                               if getattr(args, "command", None) == "sweep" else ""),
              file=sys.stderr)
        return int(ExitCode.INTERRUPTED)
