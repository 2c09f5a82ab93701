"""Test set-up shared by every test: Qt runs offscreen, before any QApplication exists."""

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
os.environ.setdefault("PYQTGRAPH_QT_LIB", "PySide6")

import errno  # noqa: E402

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

# CI (CI=true) draws the same examples every run, so a submission's verdict never depends on the draw; a
# developer's `make test` draws anew each time, which is how the property tests keep finding new cases.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture
def full_disk(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every fsync fails as on a full disk: the moment an atomic save must keep the old file."""

    def no_space(descriptor: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", no_space)
