"""Files replaced atomically: written to a temporary file beside the target, renamed over it only when complete."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TextIO

from core.checks import file_path
from core.errors import FileError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _remove_quietly(path: str) -> None:
    with contextlib.suppress(OSError):
        os.unlink(path)


class AtomicTextFile:
    """A text file that only ever appears at ``path`` complete: a failure leaves any earlier file intact.

    ``what`` names the file in messages ("the session"). Every failure raises FILE_ERROR
    naming the path; :meth:`abort` (or a failure) removes the temporary file.

    Example:
        >>> import tempfile
        >>> target = Path(tempfile.mkdtemp()) / "notes.txt"
        >>> file = AtomicTextFile(target)
        >>> file.write("hello\\n")
        >>> file.commit().read_text()
        'hello\\n'
    """

    def __init__(self, path: str | Path, what: str = "", newline: str = "") -> None:
        self.path = file_path(path, what or "file")
        self._label = f"{what} to " if what else ""
        folder = self.path.parent if str(self.path.parent) else Path(".")
        if not folder.is_dir():
            problem = "is not a folder" if folder.exists() else "does not exist"
            raise FileError(f"Cannot save {self._label}{str(self.path)!r}: {str(folder)!r} {problem}.")
        if self.path.is_dir():  # refused before anything is written, not at the rename that would fail
            raise FileError(
                f"Cannot save {self._label}{str(self.path)!r}: it is a folder; name a file in it. Nothing was overwritten."
            )
        try:
            descriptor, self._temporary = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp", dir=folder)
        except OSError as exc:
            raise FileError(f"Cannot save {self._label}{str(self.path)!r}: {exc.strerror or exc}.") from None
        self._handle: TextIO | None = None
        try:
            self._handle = os.fdopen(descriptor, "w", encoding="utf-8", newline=newline)
        except OSError as exc:
            os.close(descriptor)
            self._fail(exc)

    @property
    def open(self) -> bool:
        """True until :meth:`commit` or :meth:`abort`."""
        return self._handle is not None

    def write(self, text: str) -> None:
        """Append ``text`` to the temporary file."""
        if self._handle is None:
            raise ValueError("This file is closed.")
        with self._failing_cleanly():
            self._handle.write(text)

    def commit(self) -> Path:
        """Flush to disk and rename over ``path`` (keeping an old file's permissions); returns ``path``."""
        self._finish()
        self._replace()
        return self.path

    def _finish(self) -> None:
        """Flush the temporary file to disk and close it, with the mode the target will have: ready to rename."""
        if self._handle is None:
            raise ValueError("This file is closed.")
        handle = self._handle
        with self._failing_cleanly():
            handle.flush()
            os.fsync(handle.fileno())
            handle.close()
            # mkstemp makes the file private (0600): give it the old file's mode, or the usual one.
            if self.path.exists():
                with contextlib.suppress(OSError):
                    os.chmod(self._temporary, self.path.stat().st_mode & 0o7777)
            else:
                os.chmod(self._temporary, 0o666 & ~_umask())

    def _replace(self) -> None:
        """Rename the finished temporary file over ``path``."""
        with self._failing_cleanly():
            os.replace(self._temporary, self.path)
        self._handle = None

    @contextlib.contextmanager
    def _failing_cleanly(self) -> Iterator[None]:
        """Any failure inside drops the temporary file; an OSError becomes FILE_ERROR naming the path."""
        try:
            yield
        except OSError as exc:
            self._fail(exc)
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        """Drop what was written; any earlier file at ``path`` stays as it was. Safe to call twice."""
        handle, self._handle = self._handle, None
        if handle is not None:
            with contextlib.suppress(OSError):
                handle.close()
            _remove_quietly(self._temporary)

    def _fail(self, exc: OSError) -> None:
        self.abort()
        raise FileError(
            f"Cannot save {self._label}{str(self.path)!r}: {exc.strerror or exc}. Nothing was overwritten."
        ) from None


def commit_together(files: Sequence[AtomicTextFile]) -> list[Path]:
    """Put every one of ``files`` at its path, or none: a failure leaves every earlier file as it was.

    All are flushed to disk first (a full disk fails there, before any target changes); then
    each is renamed over its target in turn, the earlier target kept aside until all are in
    place, so a failure (or Ctrl-C) in between puts back the targets already replaced. Raises
    what the failing file raises (FILE_ERROR); every file is closed afterwards.
    """
    replaced: list[tuple[Path, Path | None]] = []  # (target, its earlier file kept aside, or None: there was none)
    try:
        for file in files:
            file._finish()
        for file in files:
            kept = _kept_aside(file.path)
            replaced.append((file.path, kept))
            file._replace()
    except BaseException:
        for file in files:
            file.abort()
        for target, kept in reversed(replaced):
            with contextlib.suppress(OSError):
                if kept is None:
                    os.unlink(target)
                else:
                    os.replace(kept, target)
                    # A target whose own rename failed is still the kept file: then rename does nothing.
                    _remove_quietly(str(kept))
        raise
    for _target, kept in replaced:
        if kept is not None:
            _remove_quietly(str(kept))
    return [file.path for file in files]


def _kept_aside(target: Path) -> Path | None:
    """A second name for ``target``'s current file (a hard link, else a copy), to put it back; None when it has none."""
    if not target.exists():
        return None
    descriptor, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent)
    os.close(descriptor)
    try:
        os.unlink(name)
        os.link(target, name)
    except OSError:  # no hard links on this file system: a copy puts it back as well
        try:
            shutil.copy2(target, name)
        except OSError as exc:
            _remove_quietly(name)
            raise FileError(f"Cannot save {str(target)!r}: {exc.strerror or exc}. Nothing was overwritten.") from None
    return Path(name)
