"""Help → twolink guide (F1): the short guide of app/model/help_text.py in a dock of the window; About's kernels line."""

from __future__ import annotations

import html
from collections.abc import Callable, Sequence

from PySide6.QtGui import QShowEvent
from PySide6.QtWidgets import QDockWidget, QTextBrowser, QWidget

from app.model.help_text import guide_html
from core import SimulationError
from core.kernel_path import kernel_in_use

Shortcuts = Callable[[], Sequence[tuple[str, str]]]
"""Gives ``(command, keys)`` for each of the window's actions that has keys, read from the actions themselves."""


class GuideDock(QDockWidget):
    """The guide, in a closable dock beside the canvas; written afresh each time it is shown."""

    def __init__(self, shortcuts: Shortcuts, parent: QWidget | None = None) -> None:
        super().__init__("twolink guide", parent)
        self.setObjectName("guideDock")
        self._shortcuts = shortcuts
        self.browser = QTextBrowser()
        self.browser.setObjectName("guideBrowser")
        self.browser.setOpenLinks(False)
        self.setWidget(self.browser)
        self.setFeatures(
            QDockWidget.DockWidgetFeature.DockWidgetClosable
            | QDockWidget.DockWidgetFeature.DockWidgetMovable
            | QDockWidget.DockWidgetFeature.DockWidgetFloatable
        )
        self.hide()

    def show_guide(self) -> None:
        """Show the guide (F1), in front of any dock it shares a place with."""
        self.show()
        self.raise_()
        self.browser.setFocus()

    def showEvent(self, event: QShowEvent) -> None:
        # Also when the saved window layout brings it back at launch.
        self.browser.setHtml(guide_html(self._shortcuts()))
        super().showEvent(event)


def kernels_line() -> str:
    """Help → About's words on which loops run the laws (:func:`core.kernel_path.kernel_in_use`), as HTML."""
    try:
        return html.escape(kernel_in_use())
    except SimulationError as error:  # TWOLINK_KERNEL unreadable, or compiled kernels asked for and missing
        return html.escape(f"none ({error.message})")
