"""Quitting with runs never saved: the question naming them (Save session…, Export CSV…, Discard, Cancel) and its answers."""

from __future__ import annotations

from collections.abc import Sequence
from enum import StrEnum

from PySide6.QtWidgets import QMessageBox, QPushButton, QWidget

from app.files.file_commands import FileCommands

#: At most this many run numbers are named; the rest are counted.
NAMED_RUNS = 10


class QuitChoice(StrEnum):
    """The quit prompt's answers."""

    SAVE_SESSION = "save_session"
    EXPORT_CSV = "export_csv"
    DISCARD = "discard"
    CANCEL = "cancel"


def run_list(numbers: Sequence[int]) -> str:
    """The run numbers as a sentence names them, the first :data:`NAMED_RUNS` only.

    >>> run_list([4]), run_list([1, 3, 4]), run_list(range(1, 15))
    ('4', '1, 3 and 4', '1, 2, 3, 4, 5, 6, 7, 8, 9, 10 and 4 more')
    """
    names = [str(number) for number in numbers]
    if len(names) > NAMED_RUNS:
        return f"{', '.join(names[:NAMED_RUNS])} and {len(names) - NAMED_RUNS} more"
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"


def unsaved_runs_text(numbers: Sequence[int]) -> str:
    """What the quit prompt asks about: the runs that would be lost.

    >>> unsaved_runs_text([2])
    'Run 2 was never saved or exported.'
    >>> unsaved_runs_text([1, 3])
    'Runs 1 and 3 were never saved or exported.'
    """
    if len(numbers) == 1:
        return f"Run {numbers[0]} was never saved or exported."
    return f"Runs {run_list(numbers)} were never saved or exported."


class QuitPrompt(QMessageBox):
    """Asks what to do with the runs ``numbers`` before quitting; :meth:`choice` is the answer once it closed."""

    def __init__(self, numbers: Sequence[int], parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("quitPrompt")
        self.setIcon(QMessageBox.Icon.Question)
        self.setWindowTitle("Quit twolink")
        self.setText(unsaved_runs_text(numbers))
        self.setInformativeText(
            "Save the session to keep them as they are (opening it replays them bit for bit), "
            "or export their samples as a results CSV."
        )
        role = QMessageBox.ButtonRole
        self.answers: dict[QuitChoice, QPushButton] = {
            QuitChoice.SAVE_SESSION: self.addButton("Save session…", role.AcceptRole),
            QuitChoice.EXPORT_CSV: self.addButton("Export CSV…", role.AcceptRole),
            QuitChoice.DISCARD: self.addButton("Discard", role.DestructiveRole),
            QuitChoice.CANCEL: self.addButton("Cancel", role.RejectRole),
        }
        for choice, button in self.answers.items():
            button.setObjectName("quit_" + choice.value)
        self.setDefaultButton(self.answers[QuitChoice.SAVE_SESSION])
        self.setEscapeButton(self.answers[QuitChoice.CANCEL])

    def choice(self) -> QuitChoice:
        """The button clicked; Cancel when the box was closed another way."""
        clicked = self.clickedButton()
        for choice, button in self.answers.items():
            if clicked is button:
                return choice
        return QuitChoice.CANCEL


def ask_before_quitting(parent: QWidget, numbers: Sequence[int]) -> QuitChoice:
    """Show the quit prompt about the runs ``numbers`` and wait for its answer."""
    prompt = QuitPrompt(numbers, parent)
    prompt.exec()
    choice = prompt.choice()
    prompt.deleteLater()
    return choice


def may_quit(files: FileCommands) -> bool:
    """Ask about runs never saved; True when the window may close now.

    Saving from the prompt quits only once the file is written: a cancelled save dialog or a
    failed save returns to the window. A long CSV export closes the window when it is written.
    """
    numbers = files.model.runs.unexported_numbers()
    if not numbers:
        return True
    choice = ask_before_quitting(files.parent, numbers)
    if choice is QuitChoice.SAVE_SESSION:
        return files.save_session()
    if choice is QuitChoice.EXPORT_CSV:
        return files.export_before_quitting()
    return choice is QuitChoice.DISCARD
