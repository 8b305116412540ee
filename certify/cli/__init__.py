"""The ``certify`` command line, one module per subcommand.

Exit status (:class:`ExitCode`): 0 all certified / all requirements hold,
1 a requirement fails or the answer is negative, 2 bad input (nothing is
written), 3 an answer is inconclusive.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from certify.cli import check, query, report
from certify.cli._common import ExitCode, Parser
from certify.errors import CertifyError

__all__ = ["ExitCode", "build_parser", "main"]


def build_parser() -> Parser:
    parser = Parser(prog="certify", description=(
        "Certify the set-points a sliding-mode controlled cable-suspended robot reaches with "
        "every cable in tension."))
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for module in (query, check, report):
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``certify`` console script."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return int(args.run(args))
    except CertifyError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return int(ExitCode.USAGE_ERROR)
    except BrokenPipeError:
        return int(ExitCode.OK)
