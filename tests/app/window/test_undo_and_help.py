"""The safety net, with real key and mouse events: Undo and Redo of strokes, deletions and Clear; the F1 guide;
the pointer's x, y, r over the canvas."""

from __future__ import annotations

import math

from PySide6.QtCore import QEvent, QPoint, QPointF, Qt
from PySide6.QtGui import QKeySequence, QMouseEvent
from PySide6.QtWidgets import QApplication, QFileDialog

import numpy as np
import pytest

from app.model.texts import wrap_tip
from app.panel.controls import ControlsPanel
from app.window.actions import CLEAR_TIP
from core import ERROR_CLASSES
from tests.app.helpers import (
    CTRL,
    SHIFT,
    DrivenClock,
    choose,
    curve_length,
    drag_to,
    keys,
    menu_bar_menus,
    pixel_size,
    press,
    release,
    run_to_end,
    save_to,
    table_numbers,
    undo,
)


def arc(radius: float, start: float, end: float, points: int = 12) -> list[tuple[float, float]]:
    return [(radius * math.cos(a), radius * math.sin(a)) for a in np.linspace(start, end, points)]


def draw(window, clock: DrivenClock, points) -> None:
    """Press at the first point, drag through the others, release at the last, the clock moving between."""
    canvas = window.canvas
    press(canvas, *points[0])
    for point in points[1:]:
        clock.advance(0.02)
        drag_to(canvas, *point)
    release(canvas, *points[-1])


def run_at_once(window) -> None:
    choose(window.controls.plot_mode_combo, "NO_PLOT")
    run_to_end(window, fastest=True)


def redo(qtbot, window) -> None:
    keys(qtbot, window, Qt.Key.Key_Z, CTRL | SHIFT)


def click_row(qtbot, window, row: int) -> None:
    """Click row ``row`` of the runs table, no key held: that run alone is selected."""
    table = window.runs_table
    rect = table.visualRect(table.table_model.index(row, 0))
    qtbot.mouseClick(table.viewport(), Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, rect.center())
    assert selected_rows(window) == [row]


def click_below_rows(qtbot, window) -> None:
    """Click the empty part of the runs table under its rows: no run is selected."""
    table = window.runs_table
    bottom = table.visualRect(table.table_model.index(table.table_model.rowCount() - 1, 0)).bottom()
    point = QPoint(10, bottom + 10)
    assert table.viewport().rect().contains(point)
    qtbot.mouseClick(table.viewport(), Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, point)
    assert selected_rows(window) == [] and window.model.selection.numbers == ()


def selected_rows(window) -> list[int]:
    return sorted(index.row() for index in window.runs_table.selectionModel().selectedRows())


def columns(result) -> list[np.ndarray]:
    return [np.array(getattr(result, name), copy=True) for name in ("t", "q1", "q2", "x", "y", "dx", "dy")]


@pytest.fixture
def active_window(make_window, qtbot):
    """A window on a driven clock, active, so its shortcuts take keys."""

    def make():
        clock = DrivenClock()
        window = make_window(clock)
        with qtbot.waitActive(window):
            window.activateWindow()
        return window, clock

    return make


# ----------------------------------------------------------------------------------------------- strokes


def test_ctrl_z_and_ctrl_shift_z_take_back_and_restore_a_stroke(active_window, qtbot):
    """The last stroke, put back bit for bit, with the menu's texts and the canvas following."""
    window, clock = active_window()
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    assert not window.commands.undo.isEnabled() and window.commands.undo.text() == "Undo"
    draw(window, clock, arc(1.2, 0.0, 0.8))
    draw(window, clock, arc(1.0, 1.0, 2.0))
    first, second = window.model.pending.strokes
    saved = [np.array(column, copy=True) for column in (second.times, second.xs, second.ys)]
    assert window.commands.undo.text() == "Undo Draw stroke" and window.commands.undo.isEnabled()

    undo(qtbot, window)
    strokes = window.model.pending.strokes
    assert len(strokes) == 1 and strokes[0] is first
    shown_x, _ = window.canvas.pending_references.getData()
    np.testing.assert_array_equal(shown_x, first.xs)  # the canvas shows only the first stroke
    assert window.commands.redo.text() == "Redo Draw stroke" and window.commands.redo.isEnabled()
    assert "Undone: Draw stroke" in window.statusBar().currentMessage()

    redo(qtbot, window)
    strokes = window.model.pending.strokes
    assert len(strokes) == 2 and strokes[0] is first and strokes[1] is second
    for column, kept in zip((strokes[1].times, strokes[1].xs, strokes[1].ys), saved, strict=True):
        np.testing.assert_array_equal(column, kept)
    assert window.model.pending.checks[1] is not None  # checked again for the panel's settings
    assert not window.commands.redo.isEnabled() and window.commands.redo.text() == "Redo"
    # Both strokes run as drawn.
    run_to_end(window, fastest=True)
    assert len(window.model.runs) == 2


def test_ctrl_z_after_run_takes_its_runs_out_and_strokes_back(active_window, qtbot):
    """Redo makes the very same runs again; more Ctrl+Z takes back the strokes, then the deletion made before them."""
    window, clock = active_window()
    run_at_once(window)
    run_at_once(window)
    click_row(qtbot, window, 0)
    window.commands.delete_runs.trigger()
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    draw(window, clock, arc(1.2, 0.0, 0.8))
    draw(window, clock, arc(1.0, 1.0, 2.0))
    strokes = window.model.pending.strokes
    assert window.commands.undo.text() == "Undo Draw stroke"

    run_to_end(window, fastest=True)
    assert window.model.pending.strokes == ()
    assert table_numbers(window) == ["2", "3", "4"]
    made = [window.model.runs.by_number(number) for number in (3, 4)]
    assert window.commands.undo.text() == "Undo Run 2 strokes"
    undo(qtbot, window)
    # The runs the strokes made are gone, the very strokes are pending again, drawn in red and checked.
    assert table_numbers(window) == ["2"]
    assert window.model.pending.strokes == strokes and window.model.pending.checks[0] is not None
    assert curve_length(window.canvas.pending_references) > 0
    assert window.commands.run.isEnabled()
    redo(qtbot, window)
    assert table_numbers(window) == ["2", "3", "4"] and window.model.pending.strokes == ()
    assert [window.model.runs.by_number(number) for number in (3, 4)] == made  # the same runs, not new ones
    assert window.model.selection.numbers == (3, 4)
    undo(qtbot, window)
    undo(qtbot, window)  # the second stroke
    assert window.model.pending.strokes == strokes[:1]
    undo(qtbot, window)
    undo(qtbot, window)  # the deletion made before the strokes were drawn
    assert table_numbers(window) == ["1", "2"] and window.model.pending.strokes == ()


# ----------------------------------------------------------------------------------------------- runs


def test_ctrl_z_brings_a_deleted_run_back_at_its_row_and_number(active_window, qtbot):
    """Delete run 2, then Ctrl+Z: row 2 again, with its very result, selected and traced on the canvas."""
    window, _ = active_window()
    for _ in range(3):
        run_at_once(window)
    run_2 = window.model.runs[1]
    result, record, saved = run_2.result, run_2.record, columns(run_2.result)
    click_row(qtbot, window, 1)
    window.runs_table.setFocus()
    qtbot.keyClick(window.runs_table, Qt.Key.Key_Delete)
    assert table_numbers(window) == ["1", "3"]
    assert window.commands.undo.text() == "Undo Delete run 2"
    assert window.statusBar().currentMessage() == "Deleted run 2 — Undo (Ctrl+Z) takes it back"

    undo(qtbot, window)
    assert table_numbers(window) == ["1", "2", "3"]
    back = window.runs_table.table_model.run(1)
    assert back.number == 2 and back.result is result and back.record is record
    for column, kept in zip(columns(back.result), saved, strict=True):
        np.testing.assert_array_equal(column, kept)
    assert selected_rows(window) == [1] and window.model.selection.numbers == (2,)
    # The canvas shows it again, with its own trace.
    trace_x, _ = window.canvas.trace.getData()
    np.testing.assert_array_equal(trace_x[: len(result)], result.x)

    redo(qtbot, window)
    assert table_numbers(window) == ["1", "3"]
    # Numbers are never reused: the next run is 4.
    run_at_once(window)
    assert table_numbers(window) == ["1", "3", "4"]


def test_undone_deletions_keep_which_runs_were_exported(active_window, qtbot, tmp_path, monkeypatch, quit_questions):
    """So quitting after Undo asks about the one run never exported, as it would have before the deletion."""
    window, _ = active_window()
    run_at_once(window)
    run_at_once(window)
    click_below_rows(qtbot, window)  # nothing selected: Export writes every run
    save_to(monkeypatch, tmp_path / "results.csv")
    assert window.files.export_results()  # runs 1 and 2 exported
    run_at_once(window)  # run 3 is not
    window.runs_table.selectAll()
    window.runs_table.setFocus()
    qtbot.keyClick(window.runs_table, Qt.Key.Key_Delete)
    assert window.commands.undo.text() == "Undo Delete runs 1, 2, 3"
    assert window.statusBar().currentMessage().startswith("Deleted runs 1, 2, 3 — Undo (Ctrl+Z)")
    assert window.model.runs.unexported_count() == 0
    undo(qtbot, window)
    assert [run.exported for run in window.model.runs] == [True, True, False]
    redo(qtbot, window)
    assert window.model.runs.unexported_count() == 0
    undo(qtbot, window)
    window.close()
    assert quit_questions == ["Run 3 was never saved or exported."]


def test_opening_a_session_empties_the_undo_history(active_window, qtbot, tmp_path, monkeypatch):
    window, _ = active_window()
    run_at_once(window)
    run_at_once(window)
    save_to(monkeypatch, tmp_path / "session.json")
    assert window.files.save_session()
    click_row(qtbot, window, 0)
    window.commands.delete_runs.trigger()
    assert window.commands.undo.isEnabled()
    monkeypatch.setattr(
        QFileDialog, "getOpenFileName", staticmethod(lambda *args, **kwargs: (str(tmp_path / "session.json"), ""))
    )
    window.files.open_session()
    qtbot.waitUntil(lambda: not window.long_work.busy, timeout=60_000)  # real work: a minute, for a loaded machine
    assert table_numbers(window) == ["1", "2"]
    assert window.history.stack.count() == 0
    assert not window.commands.undo.isEnabled() and not window.commands.redo.isEnabled()


def test_undo_is_disabled_while_a_run_goes(active_window, qtbot):
    window, clock = active_window()
    run_at_once(window)
    click_row(qtbot, window, 0)
    window.commands.delete_runs.trigger()
    choose(window.controls.plot_mode_combo, "PLOT_WITH_LINKS")
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    assert window.runner.is_running
    assert not window.commands.undo.isEnabled()
    undo(qtbot, window)
    assert table_numbers(window) == []  # run 2 is going, not yet in the table; run 1 stays deleted
    window.commands.stop.trigger()
    while window.runner.is_running:
        clock.advance(1 / 60)
        window.runner.tick()
    assert window.commands.undo.isEnabled()
    undo(qtbot, window)
    assert table_numbers(window) == ["1", "2"]


# ----------------------------------------------------------------------------------------------- Clear


def test_clear_then_ctrl_z_brings_back_strokes_and_runs_shown(active_window, qtbot):
    window, clock = active_window()
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    choose(window.controls.speed_combo, math.inf)
    draw(window, clock, arc(1.2, 0.0, 0.8))
    run_to_end(window, fastest=True)  # run 1, shown
    draw(window, clock, arc(1.0, 1.0, 2.0))
    click_row(qtbot, window, 0)
    stroke = window.model.pending.strokes[0]
    trace_before = np.array(window.canvas.trace.getData()[0], copy=True)
    assert len(trace_before)

    qtbot.mouseClick(window.controls.clear_button, Qt.MouseButton.LeftButton)
    assert window.model.pending.strokes == () and window.model.selection.numbers == ()
    # pyqtgraph gives (None, None) for an emptied curve: count its points instead.
    assert curve_length(window.canvas.trace) == 0 and curve_length(window.canvas.pending_references) == 0
    assert table_numbers(window) == ["1"]  # Clear keeps the runs
    assert window.commands.undo.text() == "Undo Clear"
    assert window.statusBar().currentMessage() == (
        "Cleared the strokes not yet run and the canvas; the runs stay in the table — Undo (Ctrl+Z) takes it back"
    )

    undo(qtbot, window)
    assert window.model.pending.strokes[0] is stroke
    assert window.model.selection.numbers == (1,) and selected_rows(window) == [0]
    np.testing.assert_array_equal(window.canvas.trace.getData()[0], trace_before)
    np.testing.assert_array_equal(window.canvas.pending_references.getData()[0], stroke.xs)
    assert window.commands.undo.text() == "Undo Draw stroke"
    redo(qtbot, window)
    assert window.model.pending.strokes == () and window.model.selection.numbers == ()


def test_clear_says_what_it_clears_and_that_ctrl_z_undoes_it(window, qtbot):
    # Tooltips are wrapped at about 60 characters; the status tip is one line.
    assert window.commands.clear.toolTip() == wrap_tip(CLEAR_TIP)
    assert window.commands.clear.statusTip() == CLEAR_TIP
    assert window.controls.clear_button.toolTip() == wrap_tip(CLEAR_TIP)
    panel = ControlsPanel()  # the panel's own tip, before the window binds the button to the action
    qtbot.addWidget(panel)
    assert panel.clear_button.toolTip() == wrap_tip(CLEAR_TIP)
    assert "strokes" in CLEAR_TIP and "canvas" in CLEAR_TIP and "runs stay" in CLEAR_TIP and "Ctrl+Z" in CLEAR_TIP


def test_edit_menu_has_undo_and_redo_with_the_standard_keys(window):
    menus = menu_bar_menus(window)
    edit = [action.objectName() for action in menus["&Edit"].actions()]
    assert edit == ["undoAction", "redoAction"]
    undo_keys = window.commands.undo.shortcuts()
    redo_keys = window.commands.redo.shortcuts()
    assert QKeySequence("Ctrl+Z") in undo_keys and set(QKeySequence.keyBindings(QKeySequence.StandardKey.Undo)) <= set(
        undo_keys
    )
    assert redo_keys[0] == QKeySequence("Ctrl+Shift+Z")


# ----------------------------------------------------------------------------------------------- the guide


def test_f1_shows_the_guide_with_every_error_code_and_shortcut(active_window, qtbot):
    """A tab as wide as the panel, generated from the actions: a shortcut changed is a guide changed."""
    window, _ = active_window()
    assert not window.guide.isVisible()
    qtbot.keyClick(window, Qt.Key.Key_F1)
    assert window.guide.isVisible()
    # In the window, a tab over the panel and as wide as it: the canvas keeps its room.
    assert window.dockWidgetArea(window.guide) == Qt.DockWidgetArea.RightDockWidgetArea
    assert window.guide in window.tabifiedDockWidgets(window.parameters_dock)
    assert window.guide.width() == window.parameters_dock.width()
    text = window.guide.browser.toPlainText()
    for code in ERROR_CLASSES:
        assert code in text
    for mode in ("Given signal", "Draw then simulate", "Live follow"):
        assert mode in text
    assert "K says how fast" in text
    rows = window.commands.shortcut_rows()
    assert {"Run", "Undo", "Redo", "twolink guide", "Delete selected runs (in the runs table)"} <= {c for c, _ in rows}
    for command, shortcut in rows:
        assert command in text and shortcut in text
    # Generated from the actions themselves: a shortcut changed is a guide changed.
    window.commands.run.setShortcut(QKeySequence("F9"))
    window.guide.hide()
    qtbot.keyClick(window, Qt.Key.Key_F1)
    assert "F9" in window.guide.browser.toPlainText()
    help_menu = menu_bar_menus(window)["&Help"]
    assert [action.objectName() for action in help_menu.actions()] == ["guideAction", "aboutAction"]
    assert window.commands.guide.text() == "twolink guide"
    assert window.commands.guide.shortcuts()[0] == QKeySequence("F1")


# ----------------------------------------------------------------------------------------------- the pointer


def hover(canvas, x: float, y: float) -> QPoint:
    """The pointer moved to data point (x, y), no button held (a real move event to the viewport)."""
    point = canvas.viewport_point(x, y)
    viewport = canvas.viewport()
    event = QMouseEvent(
        QEvent.Type.MouseMove,
        QPointF(point),
        QPointF(viewport.mapToGlobal(point)),
        Qt.MouseButton.NoButton,
        Qt.MouseButton.NoButton,
        Qt.KeyboardModifier.NoModifier,
    )
    QApplication.sendEvent(viewport, event)
    return point


def test_hovering_the_canvas_shows_x_y_r_and_moves_nothing(make_window):
    """The pointer's x, y and r to a pixel; no widget or view range moves, and leaving the canvas shows dashes."""
    window = make_window(DrivenClock())
    canvas, readouts = window.canvas, window.readouts
    labels = readouts.pointer_labels
    assert {label.text() for label in labels.values()} == {"—"}
    widgets = [canvas, readouts, *readouts.value_labels.values(), *labels.values()]
    geometry = [widget.geometry() for widget in widgets]
    view_range = canvas.getPlotItem().getViewBox().viewRange()
    pixel = pixel_size(canvas)

    for x, y in ((0.3, 0.4), (-1.234, 0.567), (1.5, -0.9), (0.0, -1.7)):
        hover(canvas, x, y)
        shown_x, shown_y = readouts.pointer
        assert abs(shown_x - x) <= pixel and abs(shown_y - y) <= pixel
        assert abs(float(labels["x"].text()) - x) <= pixel + 5e-4
        assert abs(float(labels["y"].text()) - y) <= pixel + 5e-4
        assert abs(float(labels["r"].text()) - math.hypot(x, y)) <= pixel + 5e-4
        assert labels["r"].text() == f"{math.hypot(shown_x, shown_y):.3f}"
        assert [widget.geometry() for widget in widgets] == geometry
        assert canvas.getPlotItem().getViewBox().viewRange() == view_range

    QApplication.sendEvent(canvas.viewport(), QEvent(QEvent.Type.Leave))
    assert readouts.pointer is None and {label.text() for label in labels.values()} == {"—"}
    assert [widget.geometry() for widget in widgets] == geometry


def test_the_pointer_readout_follows_a_stroke_being_drawn(make_window):
    """The run's readouts stay at dashes while the stroke is drawn."""
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    canvas, readouts = window.canvas, window.readouts
    pixel = pixel_size(canvas)
    press(canvas, 1.2, 0.0)
    clock.advance(0.05)
    drag_to(canvas, 1.0, 0.6)
    assert readouts.pointer == pytest.approx((1.0, 0.6), abs=pixel)
    release(canvas, 1.0, 0.6)
    assert {label.text() for label in readouts.value_labels.values()} == {"—"}
