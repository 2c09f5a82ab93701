"""The QApplication of twolink, named so QSettings finds this app's settings (one for the app and scripted windows)."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

# pyqtgraph must bind to PySide6 whatever else is installed.
os.environ.setdefault("PYQTGRAPH_QT_LIB", "PySide6")

from PySide6.QtWidgets import QApplication  # noqa: E402  (PySide6 before pyqtgraph)

from core.version import __version__  # noqa: E402

ORGANIZATION = "twolink"
APPLICATION = "twolink"


def create_application(arguments: Sequence[str] = ()) -> QApplication:
    """The QApplication (reused if one exists), named so QSettings finds this app's settings."""
    application = QApplication.instance()
    if not isinstance(application, QApplication):
        application = QApplication([sys.argv[0] if sys.argv else "twolink", *arguments])
    application.setOrganizationName(ORGANIZATION)
    application.setApplicationName(APPLICATION)
    application.setApplicationVersion(__version__)
    return application
