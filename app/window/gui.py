"""Start the desktop app: the QApplication, the main window, and a last-resort handler that keeps tracebacks from the user."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from PySide6.QtCore import QSettings

from app.services.application import create_application
from app.services.messages import show_exceptions_in
from app.window.main_window import MainWindow

if TYPE_CHECKING:
    from app.headless.description import SimulationDescription
    from core import RunResult

__all__ = ["create_application", "create_main_window", "main", "run_scripted"]


def create_main_window(settings: QSettings | None = None) -> MainWindow:
    """The main window, with every unhandled exception shown as a message instead of a traceback."""
    window = MainWindow(settings=settings)
    show_exceptions_in(window.messages)
    return window


def main(arguments: Sequence[str] = ()) -> int:
    """Open the window and run the event loop; returns the exit code."""
    application = create_application(arguments)
    window = create_main_window()
    window.show()
    return application.exec()


def run_scripted(description: SimulationDescription, **options: Any) -> list[RunResult]:
    """The window for ``app.api.start_simulation``: see :func:`app.window.scripted.run_scripted` (contract in app.headless.api)."""
    from app.window.scripted import run_scripted as run_in_window

    return run_in_window(description, **options)
