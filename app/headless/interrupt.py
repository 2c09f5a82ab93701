"""What Ctrl-C in the command line answers: its exit code and its one line; imports nothing, so usable before numpy."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

#: Ctrl-C: 128 + SIGINT, as a shell reports a command the signal stopped.
EXIT_INTERRUPTED = 130


def interrupted_line(written: Sequence[Path] = ()) -> str:
    """The line Ctrl-C prints: nothing was written, or which files were, before it came.

    Example:
        >>> interrupted_line()
        'twolink: interrupted; nothing was written (earlier files are as they were).'
    """
    if not written:
        return "twolink: interrupted; nothing was written (earlier files are as they were)."
    return f"twolink: interrupted; kept {' and '.join(repr(str(path)) for path in written)}, written before."
