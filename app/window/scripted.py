"""The window as the scripting API (``app.headless.api``) opens it: preset from a description, its runs handed back when it closes."""

from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

from PySide6.QtCore import QEvent, QEventLoop, QSettings, Signal
from PySide6.QtGui import QCloseEvent
from PySide6.QtWidgets import QApplication

from app.headless.description import SimulationDescription
from app.model.jobs import Clock
from app.model.law_choice import LawChoice
from app.model.parameters import Parameters
from app.model.start_choice import StartChoice
from app.services.application import create_application
from app.services.messages import show_exceptions_in
from app.window.main_window import MainWindow
from core import Reference, RunResult, RunStatus, SimulationError

# Only these groups of the user's settings are copied into a scripted window's private settings:
# where its windows and docks were and which folders the file dialogs last showed.
COPIED_SETTINGS_GROUPS = ("window", "files")


class ScriptedWindow(MainWindow):
    """The main window for one ``start_simulation`` call: Stop while idle closes it, and closing never asks.

    Its runs go back to the script, so none is lost by closing without exporting.
    ``closed`` is emitted once the window has accepted its close.
    """

    closed = Signal()
    stop_when_idle = True

    def stop(self) -> None:
        """Stop (Esc): end the run going; with none, close the window (the original's "No, no more runs")."""
        if not self.runner.is_running:
            self.close()
            return
        super().stop()

    def closeEvent(self, event: QCloseEvent) -> None:
        if self.runner.is_running:
            self.runner.stop()
        self.model.runs.mark_exported()
        super().closeEvent(event)
        if event.isAccepted():
            self.closed.emit()


def user_settings() -> QSettings:
    """The user's own twolink settings (read only here)."""
    return QSettings()


def private_settings(folder: str, source: QSettings | None = None) -> QSettings:
    """Settings in ``folder`` that start as a copy of the user's window layout and folders, and are never copied back.

    A script's window is preset from its description; saving that into the user's own
    settings would change what their next ``twolink`` launch shows.
    """
    source = source if source is not None else user_settings()
    settings = QSettings(str(Path(folder) / "twolink-scripted.ini"), QSettings.Format.IniFormat)
    for key in source.allKeys():
        if key.split("/", 1)[0] in COPIED_SETTINGS_GROUPS:
            settings.setValue(key, source.value(key))
    return settings


def preset_parameters(description: SimulationDescription) -> Parameters:
    """The panel's values for ``description``: its mode, plot mode, arm, vmax, step, gain, solver, pose, edge and law."""
    values: dict[str, Any] = dict(
        mode=description.mode,
        plot_mode=description.plot_mode,
        l1=description.l1,
        l2=description.l2,
        vmax=description.vmax,
        h=description.h_step,
        gain=description.gain,
        solver=description.solver,
        elbow=description.elbow,
        edge=description.edge,
        start=StartChoice.of(description.start),
        law=LawChoice.of(description.law),
    )
    if description.n:
        values.update(tmin=description.tmin[0], tmax=description.tmax[0])
    known = {item.name for item in fields(Parameters)}
    return replace(Parameters(), **{name: value for name, value in values.items() if name in known})


class _GivenRuns:
    """Runs the description's given references one after the other, each loaded as the window's given signal."""

    def __init__(self, window: ScriptedWindow, references: list[Reference]) -> None:
        self.window = window
        self.count = len(references)
        self.pending = list(enumerate(references, start=1))
        window.runner.run_ended.connect(self._on_run_ended)

    def start_next(self) -> None:
        window = self.window
        # A reference refused before its first step ends no run, so go on at once to the next one.
        while self.pending and window.isVisible() and not window.runner.is_running:
            number, reference = self.pending.pop(0)
            window.model.use_reference(reference, "", label=f"Script: signal {number} of {self.count}")
            window.model.run()

    def _on_run_ended(self, result: RunResult, error: SimulationError | None) -> None:
        # Connected after the window's own slot: the window has recorded the run and is idle again.
        if result.status is RunStatus.STOPPED:
            self.pending = []  # Stop during a run ends the batch, as Stop does in the window
        else:
            self.start_next()


def run_scripted(
    description: SimulationDescription,
    *,
    settings: QSettings | None = None,
    clock: Clock = time.perf_counter,
) -> list[RunResult]:
    """Open the twolink window for ``description`` and return its runs when the user closes it or presses Stop idle.

    The contract is documented in :func:`app.headless.api._run_in_window`. The runs returned are
    those in the runs table when the window closes, in order (deleting a row there leaves
    it out; opening a session brings that session's runs). ``settings`` defaults to a
    private copy of the user's window layout and folders, discarded afterwards, so the
    user's own settings are never written. Never calls ``sys.exit``; no timer runs after it.
    """
    application = create_application()
    quit_on_last_window = application.quitOnLastWindowClosed()
    # Closing this window must not end an event loop the caller may be running (IPython, an app).
    application.setQuitOnLastWindowClosed(False)
    previous_hook = sys.excepthook
    with tempfile.TemporaryDirectory(prefix="twolink-scripted-") as folder:
        window_settings = settings if settings is not None else private_settings(folder)
        window = ScriptedWindow(settings=window_settings, clock=clock)
        try:
            return _run_window(window, description)
        finally:
            sys.excepthook = previous_hook
            application.setQuitOnLastWindowClosed(quit_on_last_window)
            window.runner.shutdown()
            window.deleteLater()
            QApplication.sendPostedEvents(None, QEvent.Type.DeferredDelete)
            if settings is None:
                window_settings.sync()  # while its folder still exists


def _run_window(window: ScriptedWindow, description: SimulationDescription) -> list[RunResult]:
    window.setWindowTitle(f"{window.windowTitle()} — {description.mode} from a script")
    window.controls.set_parameters(preset_parameters(description))
    show_exceptions_in(window.messages)  # run_scripted puts the caller's hook back
    loop = QEventLoop()
    window.closed.connect(loop.quit)
    given = _GivenRuns(window, list(description.references())) if description.mode == "OFFLINE_GIVEN" else None
    window.show()
    window.activateWindow()
    if given is not None:
        given.start_next()
    else:
        window.messages.info(f"{window.statusBar().currentMessage()} — close the window or press Stop when done")
    if window.isVisible():
        loop.exec()
    return [run.result for run in window.model.runs]
