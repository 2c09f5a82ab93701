"""The layout at 1024×640 and up: the runs table and readouts fit, a squeezed layout is repaired at the next
launch, invalid fields keep their arrows, every tooltip is wrapped, the time plots reset their view."""

from __future__ import annotations

import itertools
import math

from PySide6.QtCore import QSettings, Qt
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QApplication, QStyle, QStyleOptionSpinBox, QWidget

import numpy as np
import pyqtgraph as pg
import pytest

from app.model.texts import TIP_WIDTH, tip_lines
from app.panel.controls import INVALID_COLOR, NumberField
from app.panel.runs_table import STATUS_COLUMN
from tests.app.helpers import choose

SIZES = [(1024, 640), (1600, 1000)]


def run_given(window, qtbot, x_expr: str = "0.6*cos(t)") -> None:
    choose(window.controls.speed_combo, math.inf)
    window.controls.x_edit.setText(x_expr)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()


def settle(window, size: tuple[int, int]) -> None:
    window.resize(*size)
    for _ in range(3):
        QApplication.processEvents()


@pytest.mark.parametrize("size", SIZES)
def test_every_runs_table_column_shows_whole_without_scrolling(make_window, qtbot, size):
    """Every cell and header fits its column; a status is short, with the code and its message in the tooltip."""
    window = make_window()
    run_given(window, qtbot)
    run_given(window, qtbot, "1.2 + 0.9*t")  # leaves the ring: POINT_NOT_REACHABLE_ERROR
    settle(window, size)
    table = window.runs_table
    header = table.horizontalHeader()
    assert not table.horizontalScrollBar().isVisible()
    assert header.length() <= table.viewport().width()
    model = table.table_model
    metrics = table.fontMetrics()
    for row, column in itertools.product(range(model.rowCount()), range(model.columnCount())):
        text = model.data(model.index(row, column))
        assert metrics.horizontalAdvance(text) < header.sectionSize(column), (row, column, text)
    for column in range(model.columnCount()):
        label = model.headerData(column, Qt.Orientation.Horizontal)
        assert header.fontMetrics().horizontalAdvance(label) < header.sectionSize(column), label
    # The short status, the whole code and its message in the tooltip.
    status = model.index(1, STATUS_COLUMN)
    assert model.data(status) == "out of reach"
    assert model.data(status, Qt.ItemDataRole.ToolTipRole).startswith("POINT_NOT_REACHABLE_ERROR: ")


def test_the_widest_numbers_fit_their_columns(make_window):
    window = make_window()
    table = window.runs_table
    metrics, header = table.fontMetrics(), table.horizontalHeader()
    for column, text in ((2, f"{10_000_000:,}"), (3, f"{1234.5678:.4g}"), (4, f"{1.2345e-13:.3g}")):
        assert metrics.horizontalAdvance(text) < header.sectionSize(column), text


def test_a_squeezed_layout_is_repaired_at_the_next_launch(make_window, tmp_path):
    """Squeezed at 800×500, the panel dragged narrow: next time the table fits and the canvas keeps its room."""
    settings = QSettings(str(tmp_path / "squeezed.ini"), QSettings.Format.IniFormat)
    first = make_window(window_settings=settings)
    settle(first, (800, 500))
    first.resizeDocks([first.parameters_dock], [120], Qt.Orientation.Horizontal)  # dragged as narrow as it goes
    QApplication.processEvents()
    first.save_settings()
    first.close()

    second = make_window(window_settings=settings)
    settle(second, (1024, 640))
    table = second.runs_table
    assert second.runs_dock.width() >= table.minimumWidth() > 0
    assert not table.horizontalScrollBar().isVisible()
    assert table.horizontalHeader().length() <= table.viewport().width()
    # The canvas keeps a usable share of the window.
    assert second.canvas.width() >= 480


@pytest.mark.parametrize("size", SIZES)
def test_the_readouts_never_run_together(make_window, qtbot, size):
    window = make_window()
    run_given(window, qtbot)
    settle(window, size)
    readouts = window.readouts
    # The widest values each field can show.
    readouts.show_sample(window.canvas.arm, -9999.999, -999.999, -999.999, 7e-99, 7e-99)
    readouts.show_pointer(-99.999, -99.999)
    labels = [label for label in readouts.findChildren(QWidget) if label.isVisible()]
    labels += [label for label in readouts.pointer_strip.findChildren(QWidget) if label.isVisible()]
    for label in labels:
        assert label.fontMetrics().horizontalAdvance(label.text()) <= label.width(), label.text()
    for group in (readouts, readouts.pointer_strip):
        boxes = [label.geometry() for label in group.findChildren(QWidget) if label.isVisible()]
        assert all(group.rect().contains(box) for box in boxes)
        for first, second in itertools.combinations(boxes, 2):
            assert not first.intersects(second), (first, second)


def test_an_invalid_spin_box_is_framed_red_and_keeps_its_arrows(make_window):
    window = make_window()
    gain = window.controls.gain_spin
    assert isinstance(gain, NumberField)
    option = QStyleOptionSpinBox()
    gain.initStyleOption(option)
    arrows = (
        gain.style()
        .subControlRect(QStyle.ComplexControl.CC_SpinBox, option, QStyle.SubControl.SC_SpinBoxUp, gain)
        .united(
            gain.style().subControlRect(
                QStyle.ComplexControl.CC_SpinBox, option, QStyle.SubControl.SC_SpinBoxDown, gain
            )
        )
    )
    inner = arrows.adjusted(2, 2, -2, -2)
    before = gain.grab().toImage().copy(inner)

    window.controls.set_problems({"gainSpin": "must be positive"})
    QApplication.processEvents()
    assert gain.property("invalid") is True and gain.mark == INVALID_COLOR
    assert gain.styleSheet() == ""  # its own sheet would replace the native arrows
    image = gain.grab().toImage()
    assert image.copy(inner) == before  # the arrows are drawn as they were
    red = [image.pixelColor(x, image.height() // 2) for x in (0, 1, image.width() - 2)]
    assert any(color.red() > 180 and color.green() < 80 for color in red)

    window.controls.set_problems({})
    QApplication.processEvents()
    assert gain.mark is None and gain.property("invalid") is False


def _tooltips(window) -> list[tuple[str, str]]:
    tips: list[tuple[str, str]] = []
    for widget in window.findChildren(QWidget):
        tips.append((widget.objectName() or type(widget).__name__, widget.toolTip()))
    for action in window.findChildren(QAction):
        tips.append((action.text(), action.toolTip()))
    for item in window.canvas.getPlotItem().items:
        if isinstance(item, pg.GraphicsObject) or hasattr(item, "toolTip"):
            tips.append((type(item).__name__, item.toolTip()))
    model = window.runs_table.table_model
    for row, column in itertools.product(range(model.rowCount()), range(model.columnCount())):
        tips.append((f"cell {row},{column}", model.data(model.index(row, column), Qt.ItemDataRole.ToolTipRole)))
    for column in range(model.columnCount()):
        tips.append(
            (f"header {column}", model.headerData(column, Qt.Orientation.Horizontal, Qt.ItemDataRole.ToolTipRole))
        )
    return [(name, tip) for name, tip in tips if tip]


def test_every_tooltip_is_wrapped_at_about_60_characters(make_window, qtbot):
    window = make_window()
    run_given(window, qtbot, "1.2 + 0.9*t")  # a run with an error: its message is a tooltip
    window.controls.set_problems({"gainSpin": "must be a positive number of reciprocal seconds, such as 10"})
    tips = _tooltips(window)
    assert len(tips) > 40
    names = {name for name, _ in tips}
    assert {"gainSpin", "runButton", "cell 0,5"} <= names
    for name, tip in tips:
        for line in tip_lines(tip):
            # A word longer than the width (an error code) stands alone on its line.
            assert len(line) <= TIP_WIDTH or " " not in line.strip(), (name, line)


def test_the_time_plots_reset_their_view_after_a_zoom(make_window, qtbot):
    """pyqtgraph's own auto range fits only the points clipped to a zoomed view: the button must do better."""
    window = make_window()
    run_given(window, qtbot)
    plots = window.time_plots
    result = window.runs_table.table_model.run(0).result
    for plot, columns in ((plots.error_plot, (result.dx, result.dy)), (plots.joint_plot, (result.q1, result.q2))):
        view = plot.getViewBox()
        view.scaleBy((0.25, 0.25))  # as the wheel does
        (x_low, x_high), (y_low, y_high) = view.viewRange()
        assert x_high - x_low < result.duration
        # pyqtgraph's "A" button: the whole run back in view.
        plot.autoBtn.clicked.emit(plot.autoBtn)
        QApplication.processEvents()
        (x_low, x_high), (y_low, y_high) = view.viewRange()
        assert x_low <= result.t[0] + 1e-9 and x_high >= result.t[-1] - 1e-9
        values = np.concatenate(columns)
        assert y_low <= values.min() and y_high >= values.max()
