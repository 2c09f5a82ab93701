"""Helpers for the app tests: clocks driven by hand, real mouse events sent to the canvas viewport, dialog answers."""

from __future__ import annotations

from PySide6.QtCore import QEvent, QPoint, QPointF, Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication, QFileDialog, QMenu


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
