"""A one-line status on stderr for runs that take more than a moment.

Shown only when the stream is a terminal and the user did not ask for quiet;
otherwise every call is a no-op, so logs and pipes never see it.
"""

from __future__ import annotations

import shutil
import sys
from typing import TextIO


class StatusLine:
    """Rewrites one terminal line in place.

    Parameters
    ----------
    stream : file, optional
        Default ``sys.stderr``.
    quiet : bool
        Never write anything.
    """

    def __init__(self, stream: TextIO | None = None, *, quiet: bool = False) -> None:
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = not quiet and bool(isatty and isatty())
        self._shown = False

    def update(self, message: str) -> None:
        """Replace the line with ``message`` (cut to the terminal width)."""
        if not self.enabled:
            return
        width = max(shutil.get_terminal_size((80, 24)).columns - 1, 10)
        self.stream.write("\r\033[K" + message[:width])
        self.stream.flush()
        self._shown = True

    def clear(self) -> None:
        """Erase the line (at the end of the run)."""
        if self.enabled and self._shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self._shown = False
