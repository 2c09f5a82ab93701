"""Compare runs in the real window: each run's colour in its row and on the canvas, several selected runs overlaid
with a legend, and parameter columns chosen from the header's context menu and kept across launches."""

from __future__ import annotations

import math

from PySide6.QtCore import QPoint, QRectF, QSettings, Qt
from PySide6.QtGui import QColor, QContextMenuEvent, QIcon, QImage
from PySide6.QtWidgets import QApplication, QComboBox, QFileDialog, QLineEdit, QStyle, QStyleOptionViewItem

import numpy as np
import pytest

import core
from app.canvas.run_overlays import LEGEND_ROWS
from app.model.colours import link_colour, run_colour, run_colour_name
from app.panel.runs_table import HEADERS
from core.session import RunRecord, Session, save_session
from core.start import StartPose
from tests.app.conftest import OFFSCREEN_SIZE_HINTS_NOTE
from tests.app.helpers import DrivenClock, choose, curve_length

# Three given signals inside the ring of the default arm (l1 = 1, l2 = 0.8), apart from each other.
SIGNALS = ("0.6*cos(t)", "0.6*cos(t) + 0.2", "0.5*cos(t) - 0.1")


def run_given(window, qtbot, x_expr: str) -> None:
    choose(window.controls.speed_combo, math.inf)
    window.controls.x_edit.setText(x_expr)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()


def three_runs(window, qtbot) -> None:
    for x_expr in SIGNALS:
        run_given(window, qtbot, x_expr)
    assert window.model.runs.numbers == [1, 2, 3]


def click_row(qtbot, window, row: int, modifier=Qt.KeyboardModifier.NoModifier) -> None:
    table = window.runs_table
    rect = table.visualRect(table.table_model.index(row, 1))
    qtbot.mouseClick(table.viewport(), Qt.MouseButton.LeftButton, modifier, rect.center())


def pen_rgb(item) -> tuple[int, int, int]:
    return item.opts["pen"].color().getRgb()[:3]


def result(window, number: int):
    run = window.model.runs.by_number(number)
    assert run is not None
    return run.result


def colour_pixels(image: QImage, rect: QRectF, rgb: tuple[int, int, int]) -> int:
    """How many pixels of ``image`` inside ``rect`` are exactly ``rgb``."""
    image = image.convertToFormat(QImage.Format.Format_RGB32)
    rows = np.frombuffer(image.constBits(), dtype=np.uint32).reshape(image.height(), image.bytesPerLine() // 4)
    box = rect.toAlignedRect().intersected(image.rect())
    inside = rows[box.top() : box.bottom() + 1, box.left() : box.right() + 1]
    return int(np.count_nonzero(inside == QColor(*rgb).rgb()))


# ------------------------------------------------------------------ colours in the table
def test_each_run_shows_its_colour_in_its_row_and_tooltip(make_window, qtbot):
    window = make_window()
    three_runs(window, qtbot)
    table = window.runs_table
    model = table.table_model
    for row, number in enumerate((1, 2, 3)):
        index = model.index(row, 0)
        swatch = model.data(index, Qt.ItemDataRole.DecorationRole)
        assert isinstance(swatch, QIcon)
        # The same colour whether the row is selected or not (Qt would tint a selected one).
        for mode in (QIcon.Mode.Normal, QIcon.Mode.Selected):
            image = swatch.pixmap(table.iconSize(), mode).toImage()
            centre = image.pixelColor(image.width() // 2, image.height() // 2)
            assert centre.getRgb()[:3] == run_colour(number)
        assert f"drawn in {run_colour_name(number)}" in model.data(index, Qt.ItemDataRole.ToolTipRole)
        # The swatch leaves the number its room: the style's text rectangle holds it whole.
        option = QStyleOptionViewItem()
        option.rect = table.visualRect(index)
        table.itemDelegate().initStyleOption(option, index)
        text_rect = table.style().subElementRect(QStyle.SubElement.SE_ItemViewItemText, option, table)
        assert table.fontMetrics().horizontalAdvance("999") <= text_rect.width()
    assert run_colour(1) != run_colour(2) != run_colour(3) != run_colour(1)


# ------------------------------------------------------------------ overlays on the canvas
def test_ctrl_clicked_runs_are_overlaid_in_colour_with_a_legend(make_window, qtbot):
    window = make_window()
    three_runs(window, qtbot)
    canvas = window.canvas
    click_row(qtbot, window, 0)
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)
    assert window.model.selection.numbers == (1, 3)

    drawn = canvas.overlays.drawn()
    assert [number for number, _, _ in drawn] == [1, 3]
    for number, trace, links in drawn:
        assert pen_rgb(trace) == run_colour(number)
        run_result = result(window, number)
        np.testing.assert_array_equal(trace.getData()[0], run_result.x)
        np.testing.assert_array_equal(trace.getData()[1], run_result.y)
        # Each run's own arm at its end, in its colour made lighter.
        assert links.isVisible() and pen_rgb(links) == link_colour(number)
        x, y = links.getData()
        assert (x[-1], y[-1]) == pytest.approx((run_result.x[-1], run_result.y[-1]), abs=1e-12)
    assert canvas.overlays.legend_texts() == ["run 1", "run 3"]

    # The legend as painted: each row's bar in its run's colour, next to its label.
    image = canvas.viewport().grab().toImage()
    for sample, label in canvas.overlays.legend.items:
        number = int(label.text.split()[1])
        bar = canvas.mapFromScene(sample.mapToScene(sample.boundingRect())).boundingRect()
        assert colour_pixels(image, QRectF(bar), run_colour(number)) >= 40, number

    # Clear of the law's toggle button in the same corner, at the smallest window size too.
    for size in ((1024, 640), (1200, 860)):
        window.resize(*size)
        for _ in range(3):
            QApplication.processEvents()
        legend = canvas.overlays.legend
        in_viewport = canvas.mapFromScene(legend.mapRectToScene(legend.boundingRect())).boundingRect()
        in_canvas = in_viewport.translated(canvas.viewport().geometry().topLeft())
        assert canvas.rect().contains(in_canvas), size
        assert not in_canvas.intersects(window.law_toggle.button.geometry()), size

    # One run alone looks as a single run always did (no legend), but in its colour.
    click_row(qtbot, window, 1)
    assert window.model.selection.numbers == (2,)
    assert [number for number, _, _ in canvas.overlays.drawn()] == [2]
    assert pen_rgb(canvas.trace) == run_colour(2)
    np.testing.assert_array_equal(canvas.trace.getData()[0], result(window, 2).x)
    assert canvas.overlays.legend_texts() == [] and not canvas.overlays.legend.isVisible()


def test_the_overlay_items_are_made_once_and_reused(make_window, qtbot):
    window = make_window()
    three_runs(window, qtbot)
    canvas = window.canvas
    plot = canvas.getPlotItem()
    click_row(qtbot, window, 0)
    click_row(qtbot, window, 1, Qt.KeyboardModifier.ControlModifier)
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)
    pool = {(trace, links) for _, trace, links in canvas.overlays.drawn()}
    assert len(pool) == 3 and (canvas.trace, canvas.links) in pool
    items = len(plot.items)
    click_row(qtbot, window, 0)
    click_row(qtbot, window, 1, Qt.KeyboardModifier.ControlModifier)
    # The slot left over is emptied, not removed.
    ((spare_trace, spare_links),) = pool - {(trace, links) for _, trace, links in canvas.overlays.drawn()}
    assert curve_length(spare_trace) == 0 and not spare_links.isVisible()
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)
    assert {(trace, links) for _, trace, links in canvas.overlays.drawn()} == pool
    assert len(plot.items) == items
    for number, trace, _ in canvas.overlays.drawn():
        assert pen_rgb(trace) == run_colour(number)
        np.testing.assert_array_equal(trace.getData()[0], result(window, number).x)


def test_scrubbing_compared_runs_moves_the_arm_in_focus(make_window, qtbot):
    """The focused run's arm follows the playhead, drawn over the other runs' arms and every trace."""
    window = make_window()
    three_runs(window, qtbot)
    canvas = window.canvas
    click_row(qtbot, window, 0)
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)  # run 3 in focus
    assert window.model.selection.focus == 3
    drawn = {number: (trace, links) for number, trace, links in canvas.overlays.drawn()}
    # The run in focus is drawn with the canvas's own items, which the playhead moves; the legend keeps table order.
    assert drawn[3] == (canvas.trace, canvas.links)
    assert canvas.overlays.legend_texts() == ["run 1", "run 3"]
    slider = window.scrub_bar.slider
    qtbot.mouseClick(slider, Qt.MouseButton.LeftButton, pos=QPoint(slider.width() // 2, slider.height() // 2))
    playhead = window.model.playhead
    assert playhead.run is window.model.runs.by_number(3)
    index = playhead.index
    focus = result(window, 3)
    assert 0 < index < len(focus) - 1
    x, y = canvas.links.getData()
    assert (x[-1], y[-1]) == pytest.approx((focus.x[index], focus.y[index]), abs=1e-12)
    assert pen_rgb(canvas.links) == link_colour(3)
    # Over the other runs' arms (which may stand at the same pose), and every arm over every trace.
    assert canvas.links.zValue() > drawn[1][1].zValue() > max(drawn[1][0].zValue(), canvas.trace.zValue())
    # The other run stays whole, its arm at its end.
    other_x, other_y = drawn[1][1].getData()
    first = result(window, 1)
    assert (other_x[-1], other_y[-1]) == pytest.approx((first.x[-1], first.y[-1]), abs=1e-12)
    np.testing.assert_array_equal(drawn[1][0].getData()[0], first.x)


def test_the_scrubbed_time_stays_as_compared_runs_come_and_go(make_window, qtbot):
    """Ctrl-clicking runs in and out keeps the playhead's time; a plain click on another run shows it at its end."""
    window = make_window()
    three_runs(window, qtbot)
    playhead = window.model.playhead
    click_row(qtbot, window, 0)
    assert playhead.run is window.model.runs.by_number(1) and playhead.at_end  # a run just selected: its end
    slider = window.scrub_bar.slider
    qtbot.mouseClick(slider, Qt.MouseButton.LeftButton, pos=QPoint(slider.width() // 3, slider.height() // 2))
    scrubbed = playhead.time
    assert 0.0 < scrubbed < float(result(window, 1).t[-1])
    # Ctrl-click run 3 into the comparison: it comes into focus at the time the scrub bar shows.
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)
    assert window.model.selection.numbers == (1, 3) and playhead.run is window.model.runs.by_number(3)
    assert playhead.time == scrubbed and result(window, 3).t[playhead.index] <= scrubbed
    x, y = window.canvas.links.getData()
    assert (x[-1], y[-1]) == pytest.approx((result(window, 3).x[playhead.index], result(window, 3).y[playhead.index]))
    # Ctrl-click it out again: run 1 back in focus, still at that time.
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)
    assert window.model.selection.numbers == (1,) and playhead.run is window.model.runs.by_number(1)
    assert playhead.time == scrubbed
    # A plain click on another run starts a new selection: shown at its end, as always.
    click_row(qtbot, window, 1)
    assert playhead.run is window.model.runs.by_number(2) and playhead.at_end


def test_the_trace_plot_mode_overlays_traces_without_links(make_window, qtbot):
    window = make_window()
    three_runs(window, qtbot)
    choose(window.controls.plot_mode_combo, "PLOT_NO_LINKS")
    window.runs_table.selectAll()
    drawn = window.canvas.overlays.drawn()
    assert len(drawn) == 3
    assert all(curve_length(trace) > 0 and not links.isVisible() for _, trace, links in drawn)


def test_a_running_run_is_drawn_in_its_colour_alone(make_window, qtbot):
    """The compared runs and their legend go while a new run plays."""
    clock = DrivenClock()
    window = make_window(clock)
    three_runs(window, qtbot)
    window.runs_table.selectAll()
    assert len(window.canvas.overlays.drawn()) == 3
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()  # run 4, played at 1x on the driven clock
    for _ in range(10):
        clock.advance(1 / 60)
        window.runner.tick()
    canvas = window.canvas
    assert window.runner.is_running
    assert pen_rgb(canvas.trace) == run_colour(4) and pen_rgb(canvas.links) == link_colour(4)
    assert curve_length(canvas.trace) > 0
    assert [number for number, _, _ in canvas.overlays.drawn()] == [4]
    assert not canvas.overlays.legend.isVisible()
    window.stop()


def test_a_large_legend_lists_the_first_runs_and_counts_the_rest(make_window, qtbot):
    window = make_window()
    arm = core.Arm(1.0, 0.8)
    reference = core.Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.2, 0.01)
    for _ in range(LEGEND_ROWS + 3):
        window.model.runs.add(core.simulate(arm, reference, vmax=1.0))
    table = window.runs_table
    table.setFocus()
    qtbot.keyClick(table, Qt.Key.Key_A, Qt.KeyboardModifier.ControlModifier)
    assert len(window.model.selection.numbers) == LEGEND_ROWS + 3
    texts = window.canvas.overlays.legend_texts()
    assert texts == [f"run {n}" for n in range(1, LEGEND_ROWS)] + ["+ 4 more runs"]
    assert len(window.canvas.overlays.drawn()) == LEGEND_ROWS + 3


def test_exported_animation_frames_draw_the_run_in_its_colour(make_window, qtbot, tmp_path, monkeypatch):
    window = make_window()
    three_runs(window, qtbot)
    click_row(qtbot, window, 1)
    monkeypatch.setattr(QFileDialog, "getExistingDirectory", staticmethod(lambda *a, **k: str(tmp_path)))
    assert window.files.export_frames()
    qtbot.waitUntil(lambda: not window.long_work.busy, timeout=10_000)
    image = QImage(str(tmp_path / "run2_frames" / "run2_frame_0001.png"))
    everywhere = QRectF(0, 0, image.width(), image.height())
    # The joints are filled discs in the run's link colour; neither run 1's colour nor the old dark blue is drawn.
    assert colour_pixels(image, everywhere, link_colour(2)) >= 20
    assert colour_pixels(image, everywhere, link_colour(1)) == 0
    assert colour_pixels(image, everywhere, (0, 0, 170)) == 0


# ------------------------------------------------------------------ parameter columns
# A menu popped up on the offscreen platform says it cannot raise itself or grab the keyboard; a real screen does both.
menu_on_offscreen = pytest.mark.qt_log_ignore(
    OFFSCREEN_SIZE_HINTS_NOTE, r"^This plugin does not support (raise\(\)|grabbing the keyboard)$"
)


def open_header_menu(qtbot, window):
    """Right-click the runs table's header, as a user would; the columns menu opens."""
    header = window.runs_table.horizontalHeader()
    point = QPoint(header.sectionViewportPosition(1) + 5, header.height() // 2)
    event = QContextMenuEvent(QContextMenuEvent.Reason.Mouse, point, header.viewport().mapToGlobal(point))
    QApplication.sendEvent(header.viewport(), event)
    menu = window.runs_table.columns_menu
    qtbot.waitUntil(menu.isVisible)
    return menu


def tick(qtbot, window, key: str) -> None:
    menu = open_header_menu(qtbot, window)
    action = window.runs_table.column_action(key)
    qtbot.mouseClick(menu, Qt.MouseButton.LeftButton, pos=menu.actionGeometry(action).center())
    qtbot.waitUntil(lambda: not menu.isVisible())


def headers(window) -> list[str]:
    model = window.runs_table.table_model
    return [model.headerData(column, Qt.Orientation.Horizontal) for column in range(model.columnCount())]


def cells(window, row: int) -> list[str]:
    model = window.runs_table.table_model
    return [model.data(model.index(row, column)) for column in range(model.columnCount())]


def write_session(path, l1: float = 1.0) -> None:
    """A session of two given runs started off their paths: by an offset, and at joint angles."""
    common = dict(l1=l1, l2=0.8, vmax=1.0, h=0.001)
    runs = (
        RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, gain=20, start=StartPose(offset=(0.05, -0.02)), **common),
        RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, solver="euler", start=StartPose(q=(0.9, -1.6)), **common),
    )  # fmt: skip
    save_session(path, Session(runs=runs))


@menu_on_offscreen
def test_ticking_parameter_columns_shows_each_runs_parameters(make_window, qtbot, tmp_path, monkeypatch):
    """Ticked in the table header's menu, shown in the menu's order; the table scrolls sideways only when it must."""
    window = make_window()
    write_session(tmp_path / "started.json")
    monkeypatch.setattr(
        QFileDialog, "getOpenFileName", staticmethod(lambda *a, **k: (str(tmp_path / "started.json"), ""))
    )
    window.commands.open_session.trigger()
    qtbot.waitUntil(lambda: not window.long_work.busy and len(window.model.runs) == 2, timeout=10_000)
    table = window.runs_table
    assert headers(window) == list(HEADERS)
    assert not table.horizontalScrollBar().isVisible()

    menu = open_header_menu(qtbot, window)
    assert [action.text() for action in menu.actions() if action.isCheckable()] == [
        "Law", "Solver", "Gain K", "h (s)", "vmax (m/s)", "l1 (m)", "l2 (m)", "Start",
    ]  # fmt: skip
    assert not any(action.isChecked() for action in menu.actions())
    menu.hide()
    click_row(qtbot, window, 0)
    for key in ("start", "solver", "law", "gain"):
        tick(qtbot, window, key)
    # Always in the menu's order, whatever the order they were ticked in.
    assert headers(window) == [*HEADERS, "Law", "Solver", "Gain K", "Start"]
    assert cells(window, 0)[len(HEADERS) :] == ["resolved rate", "RK4", "20", "offset (0.05, -0.02)"]
    assert cells(window, 1)[len(HEADERS) :] == ["resolved rate", "Euler", "10", "q (0.9, -1.6)"]
    # The selected row is still selected whole, new columns too.
    assert window.model.selection.numbers == (1,)
    assert [index.row() for index in table.selectionModel().selectedRows()] == [0]
    # Wider than the dock: now, and only now, the table scrolls sideways; every new cell fits its column.
    QApplication.processEvents()
    header = table.horizontalHeader()
    assert header.length() > table.viewport().width() and table.horizontalScrollBar().isVisible()
    for column in range(len(HEADERS), len(headers(window))):
        for row in (0, 1):
            assert table.fontMetrics().horizontalAdvance(cells(window, row)[column]) < header.sectionSize(column)

    # The menu shows what is ticked, and unticking takes the column away.
    menu = open_header_menu(qtbot, window)
    assert [a.text() for a in menu.actions() if a.isChecked()] == ["Law", "Solver", "Gain K", "Start"]
    menu.hide()
    tick(qtbot, window, "solver")
    assert headers(window) == [*HEADERS, "Law", "Gain K", "Start"]


@menu_on_offscreen
def test_the_start_column_shows_the_offset_typed_in_the_panel(make_window, qtbot):
    window = make_window()
    run_given(window, qtbot, SIGNALS[0])
    choose(window.findChild(QComboBox, "startPoseCombo"), "offset")
    for name, text in (("startDxEdit", "0.04"), ("startDyEdit", "-0.02")):
        field = window.findChild(QLineEdit, name)
        qtbot.mouseClick(field, Qt.MouseButton.LeftButton)
        field.selectAll()
        qtbot.keyClicks(field, text)
    window.controls.gain_spin.setValue(25.0)
    run_given(window, qtbot, SIGNALS[0])
    tick(qtbot, window, "gain")
    tick(qtbot, window, "start")
    assert cells(window, 0)[len(HEADERS) :] == ["10", "on path"]
    assert cells(window, 1)[len(HEADERS) :] == ["25", "offset (0.04, -0.02)"]


@menu_on_offscreen
def test_a_run_without_parameters_shows_a_dash(make_window, qtbot):
    window = make_window()
    run_given(window, qtbot, SIGNALS[0])
    # A result that says nothing of how it was made, as one read from a results CSV.
    reference = core.Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.2, 0.01)
    window.model.runs.add(core.simulate(core.Arm(1.0, 0.8), reference, vmax=1.0))
    for key in ("h", "l1", "start"):
        tick(qtbot, window, key)
    assert cells(window, 0)[len(HEADERS) :] == ["0.001", "1", "on path"]
    assert cells(window, 1)[len(HEADERS) :] == ["—", "—", "—"]


@menu_on_offscreen
def test_the_chosen_columns_are_shown_again_at_the_next_launch(make_window, qtbot, tmp_path):
    settings = QSettings(str(tmp_path / "columns.ini"), QSettings.Format.IniFormat)
    first = make_window(window_settings=settings)
    tick(qtbot, first, "vmax")
    tick(qtbot, first, "l2")
    first.close()

    second = make_window(window_settings=settings)
    assert headers(second) == [*HEADERS, "vmax (m/s)", "l2 (m)"]
    run_given(second, qtbot, SIGNALS[0])
    assert cells(second, 0)[len(HEADERS) :] == ["1", "0.8"]
    tick(qtbot, second, "vmax")
    tick(qtbot, second, "l2")
    second.close()

    # None chosen: the default columns, and the table fits without scrolling sideways.
    third = make_window(window_settings=settings)
    assert headers(third) == list(HEADERS)


def test_an_unreadable_columns_setting_shows_the_default_columns(make_window, tmp_path):
    settings = QSettings(str(tmp_path / "odd.ini"), QSettings.Format.IniFormat)
    settings.setValue("runsTable/parameterColumns", "gain,colour,,12")
    window = make_window(window_settings=settings)
    assert headers(window) == [*HEADERS, "Gain K"]
