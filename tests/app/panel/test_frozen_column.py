"""The runs table's number column and colour swatch stay in view while its parameter columns scroll sideways."""

from __future__ import annotations

from PySide6.QtCore import QPoint, QPointF, QRect, QRectF, Qt
from PySide6.QtGui import QContextMenuEvent, QWheelEvent
from PySide6.QtWidgets import QApplication, QHeaderView

import core
from app.model.colours import run_colour
from app.model.run_columns import COLUMN_KEYS
from app.panel.runs_table import SWATCH_SIZE
from tests.app.plots.test_compare_runs import colour_pixels, menu_on_offscreen, tick

RUNS = 12


def add_runs(window, count: int = RUNS) -> None:
    arm = core.Arm(1.0, 0.8)
    reference = core.Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.05, 0.01)
    for _ in range(count):
        window.model.runs.add(core.simulate(arm, reference, vmax=1.0))


def settle() -> None:
    for _ in range(3):
        QApplication.processEvents()


def scroll_right_by_the_scroll_bar(qtbot, table) -> None:
    """Click the trough of the table's horizontal scroll bar near its right end until it is scrolled to the end."""
    bar = table.horizontalScrollBar()
    assert bar.isVisible() and bar.maximum() > 0
    for _ in range(20):
        if bar.value() == bar.maximum():
            return
        qtbot.mouseClick(bar, Qt.MouseButton.LeftButton, pos=QPoint(bar.width() - bar.height() - 3, bar.height() // 2))
    raise AssertionError("the scroll bar never reached its end")


def rows_in_view(table) -> list[int]:
    """The rows the table shows whole, top to bottom."""
    view = table.viewport().rect()
    return [
        row
        for row in range(table.table_model.rowCount())
        if view.top() <= table.rowViewportPosition(row)
        and table.rowViewportPosition(row) + table.rowHeight(row) <= view.bottom() + 1
    ]


def number_cell(table, row: int) -> QRect:
    """Where ``row``'s number cell belongs in the table: at the left edge of its rows, however they are scrolled."""
    origin = table.viewport().mapTo(table, QPoint(0, 0))
    return QRect(0, table.rowViewportPosition(row), table.columnWidth(0), table.rowHeight(row)).translated(origin)


def number_cells_in_view(table) -> list[int]:
    """The rows shown whose number cell is painted at the table's left edge, with its swatch in the run's colour."""
    image = table.grab().toImage()
    shown = []
    for row in rows_in_view(table):
        swatch = colour_pixels(image, QRectF(number_cell(table, row)), run_colour(table.table_model.run(row).number))
        if swatch >= (SWATCH_SIZE - 2) ** 2:
            shown.append(row)
    return shown


def click_number(qtbot, table, row: int, modifier=Qt.KeyboardModifier.NoModifier) -> None:
    """Click ``row``'s number cell where the user sees it (on whichever widget is there)."""
    point = number_cell(table, row).center()
    widget = table.childAt(point)
    qtbot.mouseClick(widget, Qt.MouseButton.LeftButton, modifier, widget.mapFrom(table, point))


@menu_on_offscreen
def test_numbers_and_swatches_stay_in_view_scrolled_right(make_window, qtbot):
    window = make_window()
    window.resize(1024, 640)
    add_runs(window, 4)
    for key in COLUMN_KEYS:
        tick(qtbot, window, key)
    table = window.runs_table
    settle()
    assert len(rows_in_view(table)) >= 3
    assert number_cells_in_view(table) == rows_in_view(table)

    scroll_right_by_the_scroll_bar(qtbot, table)
    settle()
    # The table's own number column went off to the left; the frozen one still shows every row's.
    assert table.horizontalScrollBar().value() > table.columnWidth(0)
    assert table.columnViewportPosition(0) + table.columnWidth(0) < 0
    assert number_cells_in_view(table) == rows_in_view(table)
    # The last column is whole in view, right of the frozen one.
    last = table.table_model.columnCount() - 1
    assert table.columnViewportPosition(last) >= table.columnWidth(0)
    assert table.columnViewportPosition(last) + table.columnWidth(last) <= table.viewport().width()

    # Ctrl-clicking the numbers selects runs, as the rows' other cells do, and puts the keys in the table.
    click_number(qtbot, table, 0)
    click_number(qtbot, table, 2, Qt.KeyboardModifier.ControlModifier)
    assert window.model.selection.numbers == (1, 3) and window.model.selection.focus == 3
    assert window.focusWidget() is table
    # Moving through the rows with the keyboard keeps the columns where they were scrolled to.
    scrolled = table.horizontalScrollBar().value()
    qtbot.keyClick(table, Qt.Key.Key_Up)
    assert window.model.selection.numbers == (2,)
    assert table.horizontalScrollBar().value() == scrolled


@menu_on_offscreen
def test_the_numbers_scroll_with_the_rows(make_window, qtbot):
    window = make_window()
    window.resize(1024, 640)
    add_runs(window)
    table = window.runs_table
    table.shown_columns.show_only(COLUMN_KEYS)
    settle()
    scroll_right_by_the_scroll_bar(qtbot, table)
    assert table.verticalScrollBar().maximum() > 0
    # A turn of the wheel over the numbers scrolls the rows.
    point = number_cell(table, 0).center()
    widget = table.childAt(point)
    at = QPointF(widget.mapFrom(table, point))
    wheel = QWheelEvent(
        at, QPointF(widget.mapToGlobal(at.toPoint())), QPoint(0, 0), QPoint(0, -360),
        Qt.MouseButton.NoButton, Qt.KeyboardModifier.NoModifier, Qt.ScrollPhase.NoScrollPhase, False,
    )  # fmt: skip
    QApplication.sendEvent(widget, wheel)
    settle()
    assert table.rowAt(0) > 0
    assert number_cells_in_view(table) == rows_in_view(table)
    # And the arrows down to the last run.
    table.setFocus()
    for _ in range(RUNS):
        qtbot.keyClick(table, Qt.Key.Key_Down)
    settle()
    assert window.model.selection.numbers == (RUNS,)
    assert RUNS - 1 in rows_in_view(table)
    assert number_cells_in_view(table) == rows_in_view(table)


@menu_on_offscreen
def test_the_number_header_stays_and_opens_the_columns_menu(make_window, qtbot):
    window = make_window()
    window.resize(1024, 640)
    add_runs(window, 1)
    table = window.runs_table
    table.shown_columns.show_only(COLUMN_KEYS)
    settle()
    scroll_right_by_the_scroll_bar(qtbot, table)
    # What is at the header's left edge, where the user sees the number column's header.
    point = QPoint(table.frameWidth() + 5, table.frameWidth() + table.horizontalHeader().height() // 2)
    widget = table.childAt(point)
    header = widget.parent()
    assert isinstance(header, QHeaderView)
    at = widget.mapFrom(table, point)
    assert table.table_model.headerData(header.logicalIndexAt(at), Qt.Orientation.Horizontal) == "#"
    event = QContextMenuEvent(QContextMenuEvent.Reason.Mouse, at, widget.mapToGlobal(at))
    QApplication.sendEvent(widget, event)
    menu = table.columns_menu
    qtbot.waitUntil(menu.isVisible)
    menu.hide()
