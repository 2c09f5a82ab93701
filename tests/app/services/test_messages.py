"""Messages where the eye is: in view at 1024×640, gone or changed once their cause is, and why Run is disabled."""

from __future__ import annotations

import math

from PySide6.QtCore import QPoint, QRect

import pytest

from tests.app.helpers import SLOW_THEN_FAST, DrivenClock, choose, draw, set_mode


def in_view(window, widget) -> bool:
    """True when ``widget`` is shown and wholly inside the window, not scrolled or clipped away."""
    if not widget.isVisible() or widget.visibleRegion().isEmpty():
        return False
    top_left = widget.mapTo(window, QPoint(0, 0))
    visible = widget.visibleRegion().boundingRect()
    return QRect(top_left, widget.size()).intersects(window.rect()) and visible.size() == widget.size()


@pytest.fixture
def small_window(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    window.resize(1024, 640)
    return window, clock


def test_under_a_disabled_run_the_hint_says_why_and_is_in_view(small_window):
    window, _ = small_window
    controls = window.controls
    hint = controls.hint_label
    assert hint.text() == "Type x(t) and y(t) or pick a preset, then Run (F5)."
    controls.x_edit.setText("0.6*cos(t")
    assert not controls.run_button.isEnabled()
    assert hint.text().startswith("Run is disabled. Fix the fields marked in red first: x(t)"), hint.text()
    assert "then Run (F5)" not in hint.text()
    assert in_view(window, hint)
    controls.x_edit.setText("0.6*cos(t)")
    assert hint.text() == "Type x(t) and y(t) or pick a preset, then Run (F5)."


def test_the_check_note_is_in_view_at_1024_by_640_unscrolled(small_window):
    window, clock = small_window
    set_mode(window, "OFFLINE_MANUAL")
    window.controls.vmax_spin.setValue(1.0)
    draw(window, clock, SLOW_THEN_FAST, seconds_per_point=0.01)
    assert "tick Retime to vmax" in window.check_note.text()
    assert in_view(window, window.check_note)


def test_a_refused_start_is_forgotten_once_its_cause_is_fixed(small_window, qtbot):
    window, _ = small_window
    window.controls.x_edit.setText("2.5 + 0*t")
    with qtbot.waitSignal(window.messages.error_reported):
        window.commands.run.trigger()
    assert "FIRST_POINT_NOT_REACHABLE_ERROR" in window.statusBar().currentMessage()
    assert window.banner.isVisible()
    window.controls.x_edit.setText("0.6*cos(t)")
    assert "FIRST_POINT_NOT_REACHABLE_ERROR" not in window.statusBar().currentMessage()
    assert window.statusBar().currentMessage() == "Given signal: Run (F5) simulates x*(t), y*(t)"
    assert not window.banner.isVisible()


def test_the_retime_advice_goes_once_retime_is_ticked(small_window):
    window, clock = small_window
    set_mode(window, "OFFLINE_MANUAL")
    window.controls.vmax_spin.setValue(1.0)
    draw(window, clock, SLOW_THEN_FAST, seconds_per_point=0.01)
    assert "tick Retime to vmax" in window.statusBar().currentMessage()
    window.controls.retime_check.setChecked(True)
    assert "tick Retime" not in window.statusBar().currentMessage()
    assert "tick Retime" not in window.check_note.text() and "will be retimed" in window.check_note.text()


def test_a_deleted_run_takes_its_message_with_it(small_window):
    window, _ = small_window
    choose(window.controls.speed_combo, math.inf)
    window.commands.run.trigger()
    while window.runner.is_running:
        window.runner.tick()
    assert window.statusBar().currentMessage().startswith("Run 1 finished")
    window.runs_table.selectRow(0)
    window.commands.delete_runs.trigger()
    assert "Run 1" not in window.statusBar().currentMessage()


def test_a_failed_run_keeps_its_banner_while_the_inputs_change(small_window, qtbot):
    """The run is still in the table with its error: changing a field does not hide what happened to it."""
    window, _ = small_window
    choose(window.controls.speed_combo, math.inf)
    window.controls.x_edit.setText("1.2 + 0.9*t")  # leaves the ring at t = 0.67 s
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()
    assert window.banner.isVisible() and window.banner.code == "POINT_NOT_REACHABLE_ERROR"
    window.controls.gain_spin.setValue(12.0)
    assert window.banner.isVisible()
    assert "POINT_NOT_REACHABLE_ERROR" not in window.statusBar().currentMessage()


@pytest.mark.parametrize("size", [(1024, 640), (1600, 1000)])
def test_the_check_note_is_kept_off_the_ring(make_window, size):
    clock = DrivenClock()
    window = make_window(clock)
    window.resize(*size)
    canvas = window.canvas
    outer = canvas.arm.outer_radius
    centred_top = canvas.viewport_point(0.0, outer).y()
    set_mode(window, "OFFLINE_MANUAL")
    window.controls.vmax_spin.setValue(1.0)
    draw(window, clock, SLOW_THEN_FAST, seconds_per_point=0.01)
    note = window.check_note
    assert note.isVisible()
    ring_top = canvas.viewport_point(0.0, outer).y() + canvas.viewport().y()
    assert ring_top > note.geometry().bottom(), (ring_top, note.geometry())
    # Without the note the ring is centred again, as large as before.
    window.commands.clear.trigger()
    assert not note.isVisible()
    assert canvas.viewport_point(0.0, outer).y() == centred_top
