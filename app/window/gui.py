"""Start the desktop app: the QApplication, the main window, and a last-resort handler that keeps tracebacks from the user."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from PySide6.QtCore import QEvent, QObject, QSettings, QTimer
from PySide6.QtWidgets import QWidget

from app.services.application import create_application
from app.services.messages import show_exceptions_in
from app.window.main_window import MainWindow
from core.kernel_path import compile_in_background

if TYPE_CHECKING:
    from app.headless.description import SimulationDescription
    from core import RunResult

__all__ = ["create_application", "create_main_window", "main", "run_scripted"]


class CompileAfterFirstPaint(QObject):
    """Starts loading the compiled kernels on their thread once ``window`` has painted, so launch never waits for them.

    Runs that start before they are loaded take the Python loops, to the same bits
    (:func:`core.kernel_path.compile_in_background`).
    """

    def __init__(self, window: QWidget) -> None:
        super().__init__(window)
        self.setObjectName("compileAfterFirstPaint")
        window.installEventFilter(self)

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:
        if event.type() == QEvent.Type.Paint:
            watched.removeEventFilter(self)
            # After this paint has been delivered, not in the middle of it.
            QTimer.singleShot(0, compile_in_background)
        return False


def create_main_window(settings: QSettings | None = None) -> MainWindow:
    """The main window, with every unhandled exception shown as a message instead of a traceback; the compiled
    kernels load once it has painted (:class:`CompileAfterFirstPaint`)."""
    window = MainWindow(settings=settings)
    show_exceptions_in(window.messages)
    CompileAfterFirstPaint(window)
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
