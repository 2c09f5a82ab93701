"""Helpers for the app tests: clocks driven by hand, real mouse events sent to the canvas viewport, dialog answers."""

from __future__ import annotations

from PySide6.QtCore import QEvent, QPoint, QPointF, QSettings, Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication, QComboBox, QFileDialog, QLineEdit, QMenu

import numpy as np

from core import COLUMNS, Arm

CTRL = Qt.KeyboardModifier.ControlModifier
SHIFT = Qt.KeyboardModifier.ShiftModifier


def menu_bar_menus(window) -> dict[str, QMenu]:
    """The menu bar's menus by their titles ("&File"), in order.

    Found as the bar's QMenu children, not with ``QAction.menu()``: PySide6 6.8 hands out a wrapper from that
    call whose C++ object is already gone when the test reads it.
    """
    bar = window.menuBar()
    menus = {menu.menuAction(): menu for menu in bar.findChildren(QMenu)}
    return {action.text(): menus[action] for action in bar.actions() if action in menus}


class DrivenClock:
    """A clock the test moves by hand: the window and its frame loop read time only from it."""

    def __init__(self, start: float = 1000.0) -> None:
        self.now = start

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


def _send(
    canvas,
    kind: QEvent.Type,
    point: QPoint,
    button: Qt.MouseButton,
    buttons: Qt.MouseButton,
    timestamp_ms: int | None = None,
) -> None:
    viewport = canvas.viewport()
    local = QPointF(point)
    global_point = QPointF(viewport.mapToGlobal(point))
    event = QMouseEvent(kind, local, global_point, button, buttons, Qt.KeyboardModifier.NoModifier)
    if timestamp_ms is not None:
        event.setTimestamp(timestamp_ms)  # the windowing system's time of the event
    QApplication.sendEvent(viewport, event)


def pointer_move(widget, point: QPoint) -> None:
    """The pointer moved to ``point`` of ``widget``'s viewport, no button held (a real move event)."""
    _send(widget, QEvent.Type.MouseMove, point, Qt.MouseButton.NoButton, Qt.MouseButton.NoButton)


def pixel_size(canvas) -> float:
    """Size of one viewport pixel of the canvas, in metres (how close a drawn point can be to the one aimed at)."""
    a = canvas.data_point(QPoint(0, 0))
    b = canvas.data_point(QPoint(100, 0))
    return abs(b[0] - a[0]) / 100.0


def press(canvas, x: float, y: float, timestamp_ms: int | None = None) -> QPoint:
    """Left-button press at data point (x, y) of the canvas; returns the pixel used."""
    point = canvas.viewport_point(x, y)
    _send(
        canvas, QEvent.Type.MouseButtonPress, point, Qt.MouseButton.LeftButton, Qt.MouseButton.LeftButton, timestamp_ms
    )
    return point


def drag_to(canvas, x: float, y: float, timestamp_ms: int | None = None) -> QPoint:
    """A move with the left button held (qtbot.mouseMove carries no button)."""
    point = canvas.viewport_point(x, y)
    _send(canvas, QEvent.Type.MouseMove, point, Qt.MouseButton.NoButton, Qt.MouseButton.LeftButton, timestamp_ms)
    return point


def release(canvas, x: float, y: float, timestamp_ms: int | None = None) -> QPoint:
    """Left-button release at data point (x, y)."""
    point = canvas.viewport_point(x, y)
    _send(
        canvas, QEvent.Type.MouseButtonRelease, point, Qt.MouseButton.LeftButton, Qt.MouseButton.NoButton, timestamp_ms
    )
    return point


class SteppingClock:
    """Every reading is ``step`` seconds after the previous one: long work looks long without real waiting."""

    def __init__(self, step: float, start: float = 1000.0) -> None:
        self.now = start
        self.step = step

    def __call__(self) -> float:
        self.now += self.step
        return self.now


def choose(combo, data) -> None:
    """Select the item of ``combo`` whose data is ``data``, as a user picking it would."""
    index = combo.findData(data)
    assert index >= 0, f"{combo.objectName()} has no item {data!r}"
    combo.setCurrentIndex(index)


def run_given_at_once(window) -> None:
    """Run the given signal with No plot, ticking the frame loop by hand until the run ends."""
    choose(window.controls.plot_mode_combo, "NO_PLOT")
    window.commands.run.trigger()
    while window.runner.is_running:
        window.runner.tick()


def save_to(monkeypatch, path) -> None:
    """Answer the next Save dialogs with ``path``, as a user typing it would."""
    monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(lambda *args, **kwargs: (str(path), "")))


def drag_right_until_the_run_ends(
    window, clock: DrivenClock, x: float, y: float, frames: int, step: float = 0.01, frame: float = 1 / 60
) -> None:
    """Hold the button and move ``step`` m to the right each frame from ``(x, y)``, until the live run ends."""
    for k in range(1, frames + 1):
        clock.advance(frame)
        drag_to(window.canvas, x + step * k, y)
        window.runner.tick()
        if not window.runner.is_running:
            break


def curve_length(item) -> int:
    """The number of points a pyqtgraph curve shows (its ``getData`` is ``(None, None)`` once emptied)."""
    xs, _ = item.getData()
    return 0 if xs is None else len(xs)


def tip_text(widget) -> str:
    """A widget's tooltip as one line of plain words: unwrapped, tags removed, entities unescaped."""
    import html

    from app.model.texts import tip_lines

    return html.unescape(" ".join(tip_lines(widget.toolTip())))


def run_to_end(window, fastest: bool = False) -> None:
    """Run (F5), then drive the frame loop until every queued run has ended; ``fastest``: at the fastest speed first."""
    if fastest:
        speed = window.controls.speed_combo
        speed.setCurrentIndex(speed.count() - 1)
    window.commands.run.trigger()
    while window.runner.is_running:
        window.runner.tick()


def set_mode(window, mode: str) -> None:
    combo = window.controls.mode_combo
    combo.setCurrentIndex(combo.findData(mode))


def draw(window, clock: DrivenClock, points, seconds_per_point: float = 0.01) -> None:
    """Press at the first point, drag through the others, release at the last, the clock moving between."""
    canvas = window.canvas
    press(canvas, *points[0])
    for point in points[1:]:
        clock.advance(seconds_per_point)
        drag_to(canvas, *point)
    release(canvas, *points[-1])


def open_from(monkeypatch, path) -> None:
    monkeypatch.setattr(QFileDialog, "getOpenFileName", staticmethod(lambda *args, **kwargs: (str(path), "")))


def runs_of(window) -> list:
    return [window.runs_table.table_model.run(row).result for row in range(window.runs_table.table_model.rowCount())]


def assert_same_runs(restored, original) -> None:
    assert len(restored) == len(original)
    for number, (again, first) in enumerate(zip(restored, original, strict=True), start=1):
        assert (again.mode, again.status, again.message) == (first.mode, first.status, first.message), number
        for name in COLUMNS:
            assert np.array_equal(getattr(again, name), getattr(first, name)), (number, name)


def other_settings(tmp_path, name: str) -> QSettings:
    return QSettings(str(tmp_path / f"{name}.ini"), QSettings.Format.IniFormat)


def start_combo(window) -> QComboBox:
    return window.findChild(QComboBox, "startPoseCombo")


def edit(window, name: str) -> QLineEdit:
    return window.findChild(QLineEdit, name)


def type_into(qtbot, field: QLineEdit, text: str) -> None:
    """Click the field, select what it holds and type ``text`` over it."""
    qtbot.mouseClick(field, Qt.MouseButton.LeftButton)
    field.selectAll()
    qtbot.keyClicks(field, text)


def finite(item) -> tuple[np.ndarray, np.ndarray]:
    """The finite points of a NaN-broken curve item."""
    x, y = item.getData()
    if x is None:
        return np.empty(0), np.empty(0)
    keep = np.isfinite(x) & np.isfinite(y)
    return x[keep], y[keep]


# 0.5 m/s for 0.2 s (y 0 -> 0.1), then 5 m/s for 0.08 s (y 0.1 -> 0.5): only the second part is too fast.
SLOW_THEN_FAST = [(1.0, 0.005 * k) for k in range(21)] + [(1.0, 0.1 + 0.05 * k) for k in range(1, 9)]


def undo(qtbot, window) -> None:
    keys(qtbot, window, Qt.Key.Key_Z, CTRL)


def table_numbers(window) -> list[str]:
    model = window.runs_table.table_model
    return [model.data(model.index(row, 0)) for row in range(model.rowCount())]


def keys(qtbot, widget, key: Qt.Key, modifiers: Qt.KeyboardModifier) -> None:
    """Press and release ``key`` with ``modifiers`` held, then let go of the modifiers.

    QTest's own release of a modifier still carries it, so Qt would go on believing it held (and a
    later click or ``selectRow`` would extend the selection); a real keyboard's release does not.
    """
    qtbot.keyClick(widget, key, modifiers)
    for modifier, modifier_key in ((CTRL, Qt.Key.Key_Control), (SHIFT, Qt.Key.Key_Shift)):
        if modifiers & modifier:
            qtbot.keyRelease(widget, modifier_key)
    assert QApplication.keyboardModifiers() == Qt.KeyboardModifier.NoModifier


#: How far a tool sticks out past the tip, along the second link (m).
TOOL = 0.1


#: The two-link arm's own joint positions, kept before a test gives the arm a tool.
TWO_LINK_JOINTS = Arm.joint_positions


def with_a_tool(arm: Arm, q1, q2) -> np.ndarray:
    """Arm's joint positions and one more: a tool point past the tip, so a drawing of three fixed points fails."""
    joints = TWO_LINK_JOINTS(arm, q1, q2)
    along = (joints[..., 2, :] - joints[..., 1, :]) / arm.l2
    return np.concatenate((joints, (joints[..., 2, :] + TOOL * along)[..., None, :]), axis=-2)
