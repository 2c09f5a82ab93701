"""Files read whole, with a size bound: an endless stream or a device is refused before it fills the memory."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from core.errors import FileFormatError

#: A device or a pipe is read this much at a time, so an endless one costs at most its bound.
_CHUNK = 1 << 20


def _size_text(limit: int) -> str:
    """``limit`` bytes in a few words: ``1 GiB (1,073,741,824 bytes)``."""
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if limit >= size and limit % size == 0:
            return f"{limit // size} {unit} ({limit:,} bytes)"
    return f"{limit:,} bytes"


def too_large(path: Path, limit: int, what: str, advice: str) -> FileFormatError:
    """The refusal of a file of more than ``limit`` bytes: names the file, the bound and what to do."""
    return FileFormatError(
        f"{str(path)!r} holds more than {_size_text(limit)}, the most a {what} may hold: {advice} "
        "(A device or an endless stream is never a valid file.)"
    )


def read_bounded(path: Path, limit: int, what: str, advice: str) -> bytes:
    """The bytes of ``path``, or FILE_FORMAT_ERROR (:func:`too_large`) when it holds more than ``limit``.

    A regular file is measured first and refused without reading it; anything else (a pipe,
    ``/dev/zero``) is read a chunk at a time, at most ``limit + 1`` bytes. Opening and reading
    raise ``OSError`` as :meth:`Path.open` does, for the caller to word.

    Example:
        >>> import tempfile
        >>> with tempfile.NamedTemporaryFile() as file:
        ...     _ = file.write(b"t,x,y")
        ...     file.flush()
        ...     read_bounded(Path(file.name), 10, "reference CSV", "split it.")
        b't,x,y'
    """
    with path.open("rb") as handle:
        status = os.fstat(handle.fileno())
        regular = stat.S_ISREG(status.st_mode)
        if regular and status.st_size > limit:
            raise too_large(path, limit, what, advice)
        # A regular file comes in one read of its size; one more read confirms the end (it may have grown).
        chunks: list[bytes] = []
        held = 0
        wanted = status.st_size + 1 if regular else _CHUNK
        while held <= limit:
            chunk = handle.read(min(max(wanted, 1), limit + 1 - held))
            if not chunk:
                return b"".join(chunks)  # one chunk: the same bytes object, not a copy
            chunks.append(chunk)
            held += len(chunk)
            wanted = _CHUNK
    raise too_large(path, limit, what, advice)
