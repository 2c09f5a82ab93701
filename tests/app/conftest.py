"""Fixtures for the app tests: a window with its own settings file and clock, real mouse events, no timers left."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from PySide6.QtCore import QSettings, QTimer
from PySide6.QtWidgets import QApplication, QMessageBox

import pyqtgraph as pg
import pytest

from app.files.quit_prompt import QuitChoice, QuitPrompt
from app.window.main_window import MainWindow

# The offscreen platform cannot resize native windows to their layout's size hints and says so
# whenever a window's minimum size changes; on a real screen (xcb, cocoa, windows) it is silent.
# Only that one message is tolerated: every other Qt warning still fails the test.
OFFSCREEN_SIZE_HINTS_NOTE = r"^This plugin does not support propagateSizeHints\(\)$"


def pytest_collection_modifyitems(items) -> None:
    here = Path(__file__).parent
    for item in items:
        if here in Path(str(item.path)).parents:
            item.add_marker(pytest.mark.qt_log_ignore(OFFSCREEN_SIZE_HINTS_NOTE))


@pytest.fixture(autouse=True)
def no_mouse_rate_limit():
    """pyqtgraph drops mouse moves beyond a rate; tests send them fast."""
    previous = pg.getConfigOption("mouseRateLimit")
    pg.setConfigOption("mouseRateLimit", -1)
    yield
    pg.setConfigOption("mouseRateLimit", previous)


@pytest.fixture
def settings(tmp_path) -> QSettings:
    """Settings in a file of this test's own, never the user's."""
    return QSettings(str(tmp_path / "twolink.ini"), QSettings.Format.IniFormat)


@pytest.fixture
def out(tmp_path):
    """The folder exports are written into (tmp_path itself holds the window's settings file)."""
    folder = tmp_path / "out"
    folder.mkdir()
    return folder


class QuitQuestions(list):
    """The texts of the questions asked, in order; the quit prompt is answered with ``answer``."""

    answer = QuitChoice.DISCARD


@pytest.fixture
def quit_questions(monkeypatch) -> QuitQuestions:
    """Replace the modal questions with a recorder: the quit prompt gets its ``answer`` button clicked (Discard
    unless a test says otherwise), any other question Discard."""
    asked = QuitQuestions()

    def answer(parent, title, text, *args, **kwargs):
        asked.append(text)
        return QMessageBox.StandardButton.Discard

    def click_the_answer(prompt: QuitPrompt) -> int:
        asked.append(prompt.text())
        prompt.answers[asked.answer].click()
        return 0

    monkeypatch.setattr(QMessageBox, "question", staticmethod(answer))
    monkeypatch.setattr(QuitPrompt, "exec", click_the_answer)
    return asked


@pytest.fixture
def make_window(qtbot, settings, quit_questions) -> Callable[..., MainWindow]:
    """Build shown windows; on teardown close them and check no timer is left running."""
    windows: list[MainWindow] = []

    def make(clock: Callable[[], float] = time.perf_counter, window_settings: QSettings | None = None) -> MainWindow:
        window = MainWindow(settings=window_settings if window_settings is not None else settings, clock=clock)
        window.resize(1200, 860)
        window.show()
        qtbot.waitExposed(window)
        windows.append(window)
        return window

    yield make
    for window in windows:
        window.close()
        QApplication.processEvents()
        running = [timer.objectName() or repr(timer) for timer in window.findChildren(QTimer) if timer.isActive()]
        assert not running, f"timers still running after the test: {running}"
        window.deleteLater()
    QApplication.processEvents()


@pytest.fixture
def window(make_window) -> MainWindow:
    """A window on the real clock."""
    return make_window()
