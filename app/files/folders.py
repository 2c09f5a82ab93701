"""The folder each kind of file dialog opens in: where the user last went for that kind, kept in QSettings."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path

from PySide6.QtCore import QSettings

#: The folder any file dialog went to last: where a kind never used yet starts.
ANY_KIND_KEY = "files/last_folder"


class FileKind(StrEnum):
    """The kinds of file a dialog asks for; each remembers its folder under ``files/<value>_folder``."""

    REFERENCE = "reference"
    RESULTS = "export"  # "export" was the key before the other exports had folders of their own
    PICTURE = "picture"
    FRAMES = "frames"
    ANIMATION = "animation"
    SESSION = "session"


class FolderMemory:
    """Where each kind of file dialog starts: that kind's last folder, else the last folder of any kind, else home.

    A folder since removed gives way to its nearest parent that still exists.
    """

    def __init__(self, settings: QSettings) -> None:
        self.settings = settings

    def last(self, kind: FileKind) -> Path:
        """The folder a dialog for ``kind`` opens in."""
        for key in (f"files/{kind.value}_folder", ANY_KIND_KEY):
            value = self.settings.value(key)
            if value:
                folder = _existing(Path(str(value)))
                if folder is not None:
                    return folder
        return Path.home()

    def remember(self, kind: FileKind, folder: str | Path) -> None:
        """Start the next dialog for ``kind`` (and for kinds never used yet) in ``folder``."""
        absolute = str(Path(folder).absolute())
        self.settings.setValue(f"files/{kind.value}_folder", absolute)
        self.settings.setValue(ANY_KIND_KEY, absolute)


def _existing(folder: Path) -> Path | None:
    """``folder``, or its nearest parent that is a folder, or ``None`` (the root of a drive gone)."""
    for candidate in (folder, *folder.parents):
        if candidate.is_dir():
            return candidate
    return None
