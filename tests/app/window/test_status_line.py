"""The status bar: long messages cut at a word (the whole text in the tooltip), one clock with the readouts, and
a live run's catch-up said while it goes."""

from __future__ import annotations

import re

from PySide6.QtCore import QEvent, QPoint, Qt
from PySide6.QtGui import QHelpEvent
from PySide6.QtWidgets import QApplication, QToolTip

import pytest

from app.services.messages import HOLD_SECONDS
from tests.app.helpers import DrivenClock, choose, drag_to, press, release, set_mode

FRAME = 1 / 60
LONG_MESSAGE = (
    "Live follow: the previous run is still catching up — press again in a moment, or slow the cursor down "
    "so that the arm keeps up with it, and release the button once the tip is where the stroke should end; "
    "Esc stops the run where it is and keeps its samples for the table, the plots and the exports."
)


def shown_time(text: str) -> str:
    """The ``t = 1.234 s`` a status line names, as its digits."""
    found = re.search(r"t = (-?[0-9.]+) s", text)
    assert found, text
    return found.group(1)


def readout_time(window) -> str:
    return window.readouts.value_labels["t"].text().removesuffix(" s")


# The offscreen platform cannot raise the tooltip's window (nor size windows to their hints), and says so;
# a screen does both silently. This marker replaces the one every app test gets, so it names both.
@pytest.mark.qt_log_ignore(r"^This plugin does not support (raise|propagateSizeHints)\(\)$")
def test_a_long_message_is_cut_at_a_word_and_whole_in_its_tip(make_window, qtbot):
    window = make_window(DrivenClock())
    bar = window.statusBar()
    window.messages.info(LONG_MESSAGE)
    qtbot.waitUntil(lambda: bar.toolTip() != "")
    cut = bar.shown_message
    assert cut.endswith("…") and len(cut) < len(LONG_MESSAGE)
    kept = cut.removesuffix("…")
    # Cut where a word ends: the message goes on with a space (or a mark before one), never mid-word.
    assert LONG_MESSAGE.startswith(kept) and LONG_MESSAGE[len(kept)] in " ,;:—"
    # Drawn left of the pointer's readout, within the space Qt gives the message.
    strip = window.readouts.pointer_strip
    assert bar.message_rect().right() < strip.x()
    assert bar.fontMetrics().horizontalAdvance(cut) <= bar.message_rect().width()
    # Hovering the status bar shows the whole message.
    point = QPoint(bar.message_rect().center())
    QApplication.sendEvent(bar, QHelpEvent(QEvent.Type.ToolTip, point, bar.mapToGlobal(point)))
    qtbot.waitUntil(lambda: QToolTip.isVisible())
    assert QToolTip.text().replace("\n", " ") == LONG_MESSAGE
    QToolTip.hideText()
    # A message that fits is drawn whole, and has no tooltip to repeat it.
    window.messages.info("Run 1 finished")
    qtbot.waitUntil(lambda: bar.toolTip() == "")
    assert bar.shown_message == "Run 1 finished" == bar.currentMessage()


def test_a_message_cut_when_narrow_is_whole_when_wide(make_window, qtbot):
    window = make_window(DrivenClock())
    bar = window.statusBar()
    text = LONG_MESSAGE[:200]
    window.resize(2400, window.height())
    window.messages.info(text)
    qtbot.waitUntil(lambda: bar.width() >= 2000)
    assert bar.shown_message == text and bar.toolTip() == ""
    window.resize(window.minimumSizeHint().width(), window.height())
    qtbot.waitUntil(lambda: bar.toolTip() != "")
    assert bar.shown_message.endswith("…") and bar.toolTip().replace("\n", " ") == text


def test_the_status_bar_and_the_readouts_show_one_time(make_window):
    """One clock: at every frame the status line names the time the readouts show. A message about something
    else, said meanwhile, stays readable for a while first."""
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.preset_combo, "example1")
    choose(window.controls.speed_combo, 0.25)  # 1.1 s of run over 4.4 s
    window.commands.run.trigger()
    assert window.statusBar().currentMessage() == "Run 1 running…"
    compared = 0
    said_at = None
    while window.runner.is_running:
        clock.advance(FRAME)
        window.runner.tick()
        message = window.statusBar().currentMessage()
        if not window.runner.is_running:
            break
        if said_at is not None and clock.now - said_at < HOLD_SECONDS:
            assert message == "No run to export as frames yet: Run something first."
            continue
        assert message.startswith("Run 1: t = ")
        assert shown_time(message) == readout_time(window)
        compared += 1
        if compared == 30:
            window.files.export_frames()  # answered in the status bar, while the run goes
            said_at = clock.now
    assert compared > 100 and said_at is not None


def frame(window, clock, to=None) -> str:
    """The next display frame, the held cursor moved to ``to`` first if given; what the status bar says after it."""
    clock.advance(FRAME)
    if to is not None:
        drag_to(window.canvas, *to)
    window.runner.tick()
    return window.statusBar().currentMessage()


def test_a_released_live_run_says_it_is_catching_up(make_window, qtbot):
    clock = DrivenClock()
    window = make_window(clock)
    set_mode(window, "ONLINE")
    window.controls.vmax_spin.setValue(1.0)
    with qtbot.waitActive(window):  # so that Esc reaches its shortcut
        window.activateWindow()
    canvas = window.canvas
    press(canvas, 1.0, 0.0)
    assert window.statusBar().currentMessage() == "Run 1: following the cursor — release to end"
    for k in range(1, 30):
        message = frame(window, clock, (1.0, 0.01 * k))
        assert message.endswith(", following the cursor — release to end")
        assert shown_time(message) == readout_time(window)
    # A jump of 0.6 m in a frame, then the release there: at vmax = 1 m/s the arm needs over half a second.
    frame(window, clock, (1.0, -0.3))
    release(canvas, 1.0, -0.3)
    job = window.runner.job
    assert job is not None, window.statusBar().currentMessage()
    assert job.released and job.simulator.catching_up
    message = frame(window, clock)
    assert message.endswith(", catching up — Esc stops")
    assert shown_time(message) == readout_time(window)
    for _ in range(5):
        message = frame(window, clock)
        assert "catching up — Esc stops" in message and shown_time(message) == readout_time(window)
    qtbot.keyClick(window, Qt.Key.Key_Escape)
    assert not window.runner.is_running
    message = window.statusBar().currentMessage()
    assert message.startswith("Run 1 stopped:") and "catching up" not in message
