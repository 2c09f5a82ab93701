"""Quitting with runs never saved: the prompt names them and offers Save session…, Export CSV…, Discard and Cancel;
a save from it quits only once written."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QApplication, QFileDialog, QPushButton

import pytest

import core
from app.files.quit_prompt import QuitChoice, QuitPrompt, ask_before_quitting
from core.session import load_session
from tests.app.helpers import choose, save_to


def run_once(window, qtbot) -> None:
    choose(window.controls.preset_combo, "example1")
    choose(window.controls.speed_combo, math.inf)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()


def test_the_prompt_names_the_runs_and_offers_four_answers(qtbot, monkeypatch):
    """The real box, modal: its buttons clicked with the mouse, Esc for Cancel."""
    seen: list[tuple[str, set[str], str]] = []  # each prompt's text, its buttons' and its default's

    def answer_with(name: str | None) -> None:
        def click() -> None:
            prompt = QApplication.activeModalWidget()
            assert isinstance(prompt, QuitPrompt)
            seen.append((prompt.text(), {button.text() for button in prompt.buttons()}, prompt.defaultButton().text()))
            if name is None:
                qtbot.keyClick(prompt, Qt.Key.Key_Escape)
            else:
                qtbot.mouseClick(prompt.findChild(QPushButton, name), Qt.MouseButton.LeftButton)

        QTimer.singleShot(0, click)

    expected = {
        "quit_save_session": QuitChoice.SAVE_SESSION,
        "quit_export_csv": QuitChoice.EXPORT_CSV,
        "quit_discard": QuitChoice.DISCARD,
        "quit_cancel": QuitChoice.CANCEL,
    }
    for name, choice in expected.items():
        answer_with(name)
        assert ask_before_quitting(None, [2, 5, 7]) is choice
    text, buttons, default = seen[0]
    assert text == "Runs 2, 5 and 7 were never saved or exported."
    assert buttons == {"Save session…", "Export CSV…", "Discard", "Cancel"}
    assert default == "Save session…"
    answer_with(None)
    assert ask_before_quitting(None, list(range(1, 15))) is QuitChoice.CANCEL
    assert seen[-1][0] == "Runs 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 and 4 more were never saved or exported."


@pytest.fixture
def session_dialog(monkeypatch):
    """Answer the Save session dialog with a path ("" cancels it); records each dialog's title."""
    asked: list[str] = []

    def answer(path):
        def dialog(parent, title, start, filters, *args, **kwargs):
            asked.append(title)
            return str(path), ""

        monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(dialog))

    answer.asked = asked
    return answer


def test_save_session_from_the_prompt_saves_then_quits(window, qtbot, quit_questions, session_dialog, tmp_path):
    run_once(window, qtbot)
    run_once(window, qtbot)
    quit_questions.answer = QuitChoice.SAVE_SESSION
    target = tmp_path / "kept.json"
    session_dialog(target)
    window.commands.quit.trigger()
    assert quit_questions == ["Runs 1 and 2 were never saved or exported."]
    assert session_dialog.asked == ["Save session"]  # not Export results CSV
    assert not window.isVisible()
    assert len(load_session(target).runs) == 2


def test_a_cancelled_save_from_the_prompt_returns_to_the_window(window, qtbot, quit_questions, session_dialog):
    run_once(window, qtbot)
    quit_questions.answer = QuitChoice.SAVE_SESSION
    session_dialog("")  # Cancel in the Save dialog
    window.commands.quit.trigger()
    assert window.isVisible() and session_dialog.asked == ["Save session"]
    assert window.model.runs.unexported_count() == 1


def test_a_failed_save_from_the_prompt_keeps_the_window(window, qtbot, quit_questions, session_dialog, tmp_path):
    run_once(window, qtbot)
    quit_questions.answer = QuitChoice.SAVE_SESSION
    session_dialog(tmp_path / "missing" / "kept.json")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        window.commands.quit.trigger()
    assert reported.args[0] == "FILE_ERROR"
    assert window.isVisible()


def test_export_csv_from_the_prompt_quits_once_written(window, qtbot, quit_questions, monkeypatch, tmp_path):
    run_once(window, qtbot)
    quit_questions.answer = QuitChoice.EXPORT_CSV
    save_to(monkeypatch, "")  # Cancel in the Export dialog
    window.commands.quit.trigger()
    assert window.isVisible()
    target = tmp_path / "on-quit.csv"
    save_to(monkeypatch, target)
    window.commands.quit.trigger()
    assert not window.isVisible()
    assert len(core.read_csv(target)) == 1


def test_discard_quits_and_cancel_stays(window, qtbot, quit_questions):
    run_once(window, qtbot)
    quit_questions.answer = QuitChoice.CANCEL
    window.commands.quit.trigger()
    assert window.isVisible()
    quit_questions.answer = QuitChoice.DISCARD
    window.commands.quit.trigger()
    assert not window.isVisible()
    assert quit_questions == ["Run 1 was never saved or exported."] * 2
