"""Check before run: too-fast and out-of-ring parts of a drawn stroke are coloured with a note, and Retime to vmax."""

from __future__ import annotations

import math
import re

from PySide6.QtWidgets import QFileDialog

import numpy as np
import pytest

from tests.app.helpers import SLOW_THEN_FAST, DrivenClock, choose, draw, finite, pixel_size, run_to_end, set_mode
from tests.common import ROOT


@pytest.fixture
def draw_window(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    set_mode(window, "OFFLINE_MANUAL")
    window.controls.vmax_spin.setValue(1.0)
    return window, clock


EXAMPLES = ROOT / "resources" / "examples"


def test_a_too_fast_part_is_coloured_and_noted_with_its_speed(draw_window):
    """The note says when and how far over vmax, the error a run would stop with, and to tick Retime to vmax."""
    window, clock = draw_window
    draw(window, clock, SLOW_THEN_FAST, seconds_per_point=0.01)
    canvas = window.canvas
    pixel = pixel_size(canvas)
    fast_x, fast_y = finite(canvas.too_fast_segments)
    assert fast_y.size > 10
    # Only the fast part: from y = 0.1 (its start) to the end.
    assert fast_y.min() >= 0.1 - 2 * pixel and fast_y.max() == pytest.approx(0.5, abs=2 * pixel)
    assert finite(canvas.unreachable_segments)[0].size == 0
    assert finite(canvas.retimed_segments)[0].size == 0
    note = window.check_note.text()
    assert window.check_note.isVisible()
    match = re.search(r"too fast (\d\.\d\d) s–(\d\.\d\d) s at up to ([\d.]+) m/s over vmax 1 m/s", note)
    assert match, note
    assert float(match.group(1)) == pytest.approx(0.20, abs=0.011)
    assert float(match.group(2)) == pytest.approx(0.28, abs=0.011)
    assert float(match.group(3)) == pytest.approx(5.0, rel=0.1)
    assert "MAX_SPEED_EXCEEDED_ERROR" in note
    assert "tick Retime to vmax" in note  # the note says how to get past it
    assert "Stroke 1:" in window.statusBar().currentMessage()


def test_a_part_outside_the_ring_is_coloured_and_noted_where(draw_window):
    """The note says where and by how much the stroke leaves the ring, and the error a run would stop with."""
    window, clock = draw_window
    # 0.5 m/s along x from r = 1.5 to r = 1.9: the ring ends at 1.8.
    draw(window, clock, [(1.5 + 0.005 * k, 0.0) for k in range(81)], seconds_per_point=0.01)
    canvas = window.canvas
    out_x, _ = finite(canvas.unreachable_segments)
    assert out_x.size > 0
    assert out_x.min() == pytest.approx(1.8, abs=0.01) and out_x.max() == pytest.approx(1.9, abs=0.01)
    assert finite(canvas.too_fast_segments)[0].size == 0
    note = window.check_note.text()
    match = re.search(r"leaves the ring by ([\d.]+) m at \(1\.90, 0\.00\)", note)
    assert match, note
    assert float(match.group(1)) == pytest.approx(0.1, abs=pixel_size(canvas) + 0.005)
    assert "POINT_NOT_REACHABLE_ERROR" in note and "too fast" not in note


def test_the_colouring_follows_vmax_h_and_the_arm(draw_window):
    window, clock = draw_window
    draw(window, clock, SLOW_THEN_FAST, seconds_per_point=0.01)
    canvas, controls = window.canvas, window.controls
    assert finite(canvas.too_fast_segments)[0].size
    controls.vmax_spin.setValue(10.0)
    assert finite(canvas.too_fast_segments)[0].size == 0
    assert not window.check_note.isVisible()
    controls.h_spin.setValue(0.002)
    controls.vmax_spin.setValue(1.0)
    fast_x, _ = finite(canvas.too_fast_segments)
    assert fast_x.size > 0
    # A shorter arm puts the top of the stroke (r = 1.12) outside its ring.
    controls.l2_spin.setValue(0.1)
    out_x, out_y = finite(canvas.unreachable_segments)
    assert out_y.size and out_y.min() >= np.sqrt(1.1**2 - 1.0) - 0.02
    assert "leaves the ring" in window.check_note.text()


def test_retime_colours_the_slowed_parts_and_runs_under_vmax(draw_window):
    window, clock = draw_window
    window.controls.plot_mode_combo.setCurrentIndex(window.controls.plot_mode_combo.findData("NO_PLOT"))
    check = window.controls.retime_check
    assert check.toolTip()
    check.setChecked(True)
    draw(window, clock, SLOW_THEN_FAST, seconds_per_point=0.01)
    canvas = window.canvas
    assert finite(canvas.too_fast_segments)[0].size == 0
    slowed_x, slowed_y = finite(canvas.retimed_segments)
    assert slowed_y.size and slowed_y.min() >= 0.1 - 2 * pixel_size(canvas)
    match = re.search(r"will be retimed: ([\d.]+) s instead of ([\d.]+) s", window.check_note.text())
    assert match, window.check_note.text()
    # 0.4 m at just under 1 m/s instead of 0.08 s.
    assert float(match.group(1)) == pytest.approx(0.2 + 0.4 / 0.99, abs=0.01)
    assert float(match.group(2)) == pytest.approx(0.28, abs=0.01)
    assert "MAX_SPEED_EXCEEDED_ERROR" not in window.check_note.text()
    assert window.canvas.violation_marker.getData()[0] is None or not len(window.canvas.violation_marker.getData()[0])

    run_to_end(window)
    result = window.runs_table.table_model.run(0).result
    assert result.status == "ok"
    assert result.duration == pytest.approx(float(match.group(1)), abs=0.01)
    h = result.h
    reference_x, reference_y = result.x - result.dx, result.y - result.dy
    assert np.max(np.abs(np.diff(reference_y))) / h <= 1.0 + 1e-9
    assert np.max(np.abs(np.diff(reference_x))) / h <= 1.0 + 1e-9
    assert reference_y[-1] == pytest.approx(0.5, abs=pixel_size(canvas))
    # After the run nothing is pending: the colouring and the note are gone.
    assert finite(canvas.retimed_segments)[0].size == 0
    assert not window.check_note.isVisible()


def test_without_retime_the_stroke_stops_with_the_speed_error(draw_window, qtbot):
    window, clock = draw_window
    window.controls.plot_mode_combo.setCurrentIndex(window.controls.plot_mode_combo.findData("NO_PLOT"))
    draw(window, clock, SLOW_THEN_FAST, seconds_per_point=0.01)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        run_to_end(window)
    assert reported.args[0] == "MAX_SPEED_EXCEEDED_ERROR"


def test_given_signal_mode_shows_its_own_colouring_not_strokes(draw_window):
    window, clock = draw_window
    draw(window, clock, SLOW_THEN_FAST, seconds_per_point=0.01)
    assert finite(window.canvas.too_fast_segments)[0].size > 0
    set_mode(window, "OFFLINE_GIVEN")  # Example 1 at vmax 1: nowhere too fast, inside the ring
    assert finite(window.canvas.too_fast_segments)[0].size == 0
    assert finite(window.canvas.unreachable_segments)[0].size == 0
    assert not window.check_note.isVisible()


# 0.6 m/s along x for 1 s, then 3 m/s for the next 0.2 s (x 1.0 -> 1.6 -> 2.2: it leaves the ring at 1.8).
FAST_END_X = "1.0 + 0.6*t + 2.4*maximum(t - 1, 0)"


@pytest.fixture
def given_window(window):
    set_mode(window, "OFFLINE_GIVEN")
    choose(window.controls.speed_combo, math.inf)
    controls = window.controls
    controls.vmax_spin.setValue(1.0)
    controls.tmin_spin.setValue(0.0)
    controls.tmax_spin.setValue(1.2)
    controls.y_edit.setText("0.1 + 0*t")
    controls.x_edit.setText(FAST_END_X)
    return window


def test_a_given_signals_too_fast_and_outside_parts_are_coloured(given_window):
    """With the note in view: when and how fast, where the run will stop, and Retime to vmax enabled."""
    window = given_window
    canvas = window.canvas
    fast_x, _ = finite(canvas.too_fast_segments)
    assert fast_x.size and fast_x.min() == pytest.approx(1.6, abs=0.01) and fast_x.max() == pytest.approx(2.2, abs=0.01)
    out_x, _ = finite(canvas.unreachable_segments)
    assert out_x.size and out_x.min() >= 1.79
    note = window.check_note.text()
    assert window.check_note.isVisible()
    assert note.startswith("Given signal: too fast 1.00 s–1.20 s at up to 3 m/s over vmax 1 m/s"), note
    assert "Run will stop at t = 1.00 s with MAX_SPEED_EXCEEDED_ERROR (tick Retime to vmax" in note
    assert window.controls.retime_check.isEnabled()  # the advice can be followed in this mode
    x, _ = canvas.violation_marker.getData()
    assert list(x) == [pytest.approx(1.6, abs=1e-9)]


def test_retime_to_vmax_works_for_a_given_signal_and_replays(given_window, tmp_path, monkeypatch):
    """The retimed run stays under vmax and its session record rebuilds it bit for bit."""
    window = given_window
    window.controls.x_edit.setText("1.0 + 0.5*t + 0.7*maximum(t - 1, 0)")  # 1.2 m/s for the last 0.2 s
    assert "MAX_SPEED_EXCEEDED_ERROR" in window.check_note.text()
    window.controls.retime_check.setChecked(True)
    note = window.check_note.text()
    assert re.search(r"will be retimed: 1.24 s instead of 1.2 s \(as given too fast 1.00 s–1.20 s", note), note
    assert "MAX_SPEED_EXCEEDED_ERROR" not in note
    assert "(retimed to vmax)" in window.controls.reference_info.text()
    run_to_end(window)
    run = window.runs_table.table_model.run(0)
    result = run.result
    assert result.ok and result.t[0] == 0.0 and result.t[-1] == pytest.approx(1.0 + 0.24 / 0.99, abs=0.001)
    assert np.max(np.abs(np.diff(result.x_ref))) / result.h <= 1.0
    assert result.x_ref[-1] == pytest.approx(1.74, abs=1e-12)
    assert run.record.parameters.retime_vmax == 1.0 and run.record.input.kind == "expression"

    from core.session import replay_run

    assert replay_run(run.record).same_as(result)  # the record rebuilds the retimed run bit for bit


def test_the_shipped_reference_csv_runs_at_the_defaults(make_window, monkeypatch):
    """The fields show the file's h and t range, also when the shipped session opens it."""
    from tests.app.helpers import open_from

    window = make_window(DrivenClock())
    choose(window.controls.speed_combo, math.inf)
    monkeypatch.setattr(
        QFileDialog,
        "getOpenFileName",
        staticmethod(lambda *args, **kwargs: (str(EXAMPLES / "circle_reference.csv"), "")),
    )
    window.commands.open_reference.trigger()
    controls = window.controls
    assert (controls.h_spin.value(), controls.tmin_spin.value(), controls.tmax_spin.value()) == (0.02, 0.0, 2.0)
    assert not window.check_note.isVisible()  # nothing to warn about at vmax 1 m/s
    run_to_end(window)
    assert window.runs_table.table_model.run(0).result.ok

    # The shipped session: the file's t range in the (greyed) fields, its h once in Given signal.
    fresh = make_window(DrivenClock())
    open_from(monkeypatch, EXAMPLES / "example_session.json")
    fresh.commands.open_session.trigger()
    controls = fresh.controls
    assert controls.preset_key == "file" and controls.mode_combo.currentData() == "ONLINE"
    assert (controls.tmin_spin.value(), controls.tmax_spin.value(), controls.h_spin.value()) == (0.0, 2.0, 0.001)
    set_mode(fresh, "OFFLINE_GIVEN")
    assert controls.h_spin.value() == 0.02 and not controls.h_spin.isEnabled()
    assert [run.result.status for run in fresh.model.runs] == ["ok"] * 5
