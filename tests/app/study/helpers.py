"""What the tests of the Study dialog share: opening it from the menu, typing a study, the plot's points, mouse moves."""

from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, QPoint, Qt

from tests.app.helpers import menu_bar_menus, open_from, pointer_move, save_to
from tests.common import simulated_alone as simulated_alone


def open_study_dialog(window, qtbot):
    """Simulation → Study… (the Simulation menu's own action, as a click on it triggers it)."""
    menus = menu_bar_menus(window)
    action = next(action for action in menus["&Simulation"].actions() if action.objectName() == "studyAction")
    assert action.text() == "Study…" and action.isEnabled()
    action.trigger()
    dialog = window.studies.dialog
    assert dialog is not None and not dialog.isModal()
    qtbot.waitExposed(dialog)
    qtbot.waitUntil(lambda: dialog.windowHandle().isExposed())  # again after its first resize: it paints
    return dialog


def type_into(qtbot, edit, text: str) -> None:
    """Select what the field holds and type ``text`` over it."""
    edit.setFocus()
    qtbot.keyClick(edit, Qt.Key.Key_A, Qt.KeyboardModifier.ControlModifier)
    qtbot.keyClicks(edit, text)


def pick(qtbot, combo, data) -> None:
    """Choose an item of ``combo`` with the keyboard: Home, then Down until it is the one whose data is ``data``."""
    combo.setFocus()
    qtbot.keyClick(combo, Qt.Key.Key_Home)
    for _ in range(combo.count()):
        if combo.currentData() == data:
            return
        qtbot.keyClick(combo, Qt.Key.Key_Down)
    assert combo.currentData() == data


def pick_parameter(qtbot, dialog, name: str) -> None:
    """Choose the studied parameter with the keyboard."""
    pick(qtbot, dialog.parameter_combo, name)


def run_typed_study(window, qtbot, parameter: str, start: str, stop: str, count: str) -> None:
    """Type a range of ``parameter`` into the dialog (opened if it is not), press Run study and wait for the end."""
    dialog = window.studies.dialog
    if dialog is None or not dialog.isVisible():
        dialog = open_study_dialog(window, qtbot)
    pick_parameter(qtbot, dialog, parameter)
    type_into(qtbot, dialog.from_edit, start)
    type_into(qtbot, dialog.to_edit, stop)
    type_into(qtbot, dialog.count_edit, count)
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: window.studies.work is None, timeout=20_000)


def move_over(plot, pixel: QPoint) -> None:
    """A real mouse move (no button) over the plot's viewport at ``pixel``."""
    pointer_move(plot, pixel)


def plotted_points(plot) -> dict[int, tuple[float, float, str]]:
    """Every point the plot shows: run index -> (x, y, status of its item)."""
    points = {}
    for status, item in plot._items.items():
        for spot in item.points():
            points[int(spot.data())] = (spot.pos().x(), spot.pos().y(), str(status))
    return points


def reopened(window, make_window, qtbot, monkeypatch, path):
    """Save ``window``'s session to ``path`` and open it in a new window, its studies replayed: the new window."""
    save_to(monkeypatch, path)
    assert window.files.save_session()
    fresh = make_window()
    open_from(monkeypatch, path)
    fresh.commands.open_session.trigger()
    studies = len(window.files.shelf.studies)
    qtbot.waitUntil(lambda: fresh.model.work is None and len(fresh.files.shelf.studies) == studies, timeout=30_000)
    return fresh


class PaintedTexts(QObject):
    """The texts a label showed each time it was painted (what a user saw, not only what it holds at the end)."""

    def __init__(self, label) -> None:
        super().__init__()
        self.label = label
        self.texts: list[str] = []
        label.installEventFilter(self)

    def eventFilter(self, watched, event) -> bool:
        if event.type() == QEvent.Type.Paint:
            self.texts.append(self.label.text())
        return False
