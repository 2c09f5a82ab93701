"""The keyboard: Tab and Shift+Tab reach and leave every control of the window, and moving focus selects nothing."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication, QWidget

import pytest

from tests.app.helpers import DrivenClock, run_given_at_once

# More steps than the window has controls: a walk that has not come back by then is trapped somewhere.
MAX_STEPS = 100


def focusable_controls(window) -> set[QWidget]:
    """Every control of the window that Tab should reach: shown, enabled, taking focus from Tab, not a proxy's child."""
    return {
        widget
        for widget in window.findChildren(QWidget)
        if widget.isVisible()
        and widget.isEnabled()
        and widget.focusPolicy() & Qt.FocusPolicy.TabFocus == Qt.FocusPolicy.TabFocus
        and widget.focusProxy() is None
        and widget.window() is window
    }


def walk(window, qtbot, key: Qt.Key) -> list[QWidget]:
    """Press ``key`` on whichever widget has focus until focus is back on the Run button; the widgets passed."""
    start = window.controls.run_button
    start.setFocus(Qt.FocusReason.OtherFocusReason)
    QApplication.processEvents()
    assert QApplication.focusWidget() is start
    visited: list[QWidget] = []
    for _ in range(MAX_STEPS):
        focused = QApplication.focusWidget()
        visited.append(focused)
        qtbot.keyClick(focused, key)
        if QApplication.focusWidget() is start:
            return visited
    names = [widget.objectName() or type(widget).__name__ for widget in visited[-5:]]
    raise AssertionError(f"focus never came back to Run: trapped at {names}")


@pytest.fixture
def three_runs_selected(make_window):
    """A window with three runs in the table, all three selected, run 2 in focus."""
    window = make_window(DrivenClock())
    for _ in range(3):
        run_given_at_once(window)
    window.model.select([1, 2, 3], focus=2)
    return window


@pytest.mark.parametrize("key", [Qt.Key.Key_Tab, Qt.Key.Key_Backtab], ids=["Tab", "Shift+Tab"])
def test_tab_and_shift_tab_reach_and_leave_every_control(three_runs_selected, qtbot, key):
    window = three_runs_selected
    visited = walk(window, qtbot, key)
    # Each control once: a widget met twice in a row kept the key to itself.
    assert len(visited) == len(set(visited)), [widget.objectName() for widget in visited]
    missing = focusable_controls(window) - set(visited)
    assert not missing, sorted(widget.objectName() or type(widget).__name__ for widget in missing)
    assert window.runs_table in visited and window.canvas in visited
    # Passing through the table selected nothing: the three runs stay selected, run 2 in focus.
    assert window.model.selection.numbers == (1, 2, 3)
    assert window.model.selection.focus == 2


def test_the_guide_tab_is_reached_and_left_too(three_runs_selected, qtbot):
    window = three_runs_selected
    window.commands.guide.trigger()
    QApplication.processEvents()
    visited = walk(window, qtbot, Qt.Key.Key_Tab)
    assert window.guide.findChild(QWidget, "guideBrowser") in visited
    assert not focusable_controls(window) - set(visited)


def test_in_the_runs_table_tab_keys_keep_the_selection(three_runs_selected, qtbot):
    """Tab and Shift+Tab leave and come back, Ctrl+Tab does neither, and the arrows still move within the table."""
    window = three_runs_selected
    table = window.runs_table
    table.setFocus(Qt.FocusReason.TabFocusReason)
    # Ctrl+Tab is no way out of the table either, nor does it move from row to row there.
    qtbot.keyClick(table, Qt.Key.Key_Tab, Qt.KeyboardModifier.ControlModifier)
    assert window.model.selection.numbers == (1, 2, 3)
    qtbot.keyClick(table, Qt.Key.Key_Tab)
    assert QApplication.focusWidget() is not table
    assert window.model.selection.numbers == (1, 2, 3)
    qtbot.keyClick(QApplication.focusWidget(), Qt.Key.Key_Backtab)
    assert QApplication.focusWidget() is table
    assert window.model.selection.numbers == (1, 2, 3) and window.model.selection.focus == 2
    # The arrows still move within the table: Up selects the run above the one in focus.
    qtbot.keyClick(table, Qt.Key.Key_Up)
    assert window.model.selection.numbers == (1,)
    assert QApplication.focusWidget() is table
