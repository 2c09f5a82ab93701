"""Drawing strokes on the canvas with real mouse events, and simulating them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.app.helpers import DrivenClock, drag_to, draw, pixel_size, press, release, run_to_end, set_mode


def test_a_stroke_drawn_with_the_mouse_keeps_its_data_points(make_window):
    """Each point within a pixel of the one drawn, at the times drawn, and the view neither pans nor zooms."""
    clock = DrivenClock()
    window = make_window(clock)
    set_mode(window, "OFFLINE_MANUAL")
    canvas = window.canvas
    angles = np.linspace(0.0, 1.5, 16)
    points = [(1.2 * math.cos(a), 1.2 * math.sin(a)) for a in angles]
    view_before = canvas.getPlotItem().getViewBox().viewRange()

    draw(window, clock, points)

    assert len(window.model.pending.strokes) == 1
    stroke = window.model.pending.strokes[0]
    assert len(stroke) == len(points)
    # Each point maps back to the data point drawn, within a pixel.
    pixel = pixel_size(canvas)
    assert np.max(np.abs(stroke.xs - [p[0] for p in points])) <= pixel
    assert np.max(np.abs(stroke.ys - [p[1] for p in points])) <= pixel
    np.testing.assert_allclose(np.diff(stroke.times), 0.01, rtol=1e-9)
    # Drawing never pans or zooms the view: the only change is the room made for the check
    # note above the ring once the stroke is released.
    canvas.set_top_margin(0)
    assert canvas.getPlotItem().getViewBox().viewRange() == view_before
    # The stroke is shown in red as a pending reference.
    shown_x, shown_y = canvas.pending_references.getData()
    np.testing.assert_array_equal(shown_x, stroke.xs)
    assert window.commands.run.isEnabled()


def test_a_stroke_starting_outside_the_ring_is_refused(make_window, qtbot):
    """FIRST_POINT_NOT_REACHABLE_ERROR in the banner and the status bar; inside the base's hole is outside too."""
    clock = DrivenClock()
    window = make_window(clock)
    set_mode(window, "OFFLINE_MANUAL")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        draw(window, clock, [(1.9, 0.0), (1.5, 0.0), (1.0, 0.0)])
    assert reported.args[0] == "FIRST_POINT_NOT_REACHABLE_ERROR"
    assert window.model.pending.strokes == ()
    assert window.banner.isVisible()
    assert "FIRST_POINT_NOT_REACHABLE_ERROR" in window.banner.text_label.text()
    assert "FIRST_POINT_NOT_REACHABLE_ERROR" in window.statusBar().currentMessage()
    assert not window.commands.run.isEnabled()
    # Inside the base's hole is outside the ring too.
    with qtbot.waitSignal(window.messages.error_reported):
        draw(window, clock, [(0.05, 0.0), (0.5, 0.0)])
    assert window.model.pending.strokes == ()


def test_draw_then_simulate_two_strokes_gives_two_runs(make_window, qtbot):
    clock = DrivenClock()
    window = make_window(clock)
    set_mode(window, "OFFLINE_MANUAL")
    window.controls.speed_combo.setCurrentIndex(window.controls.speed_combo.count() - 1)  # as fast as possible
    first = [(1.0, 0.1 * k) for k in range(8)]
    second = [(-0.5 - 0.1 * k, 0.6) for k in range(6)]
    draw(window, clock, first, seconds_per_point=0.2)
    draw(window, clock, second, seconds_per_point=0.2)
    assert len(window.model.pending.strokes) == 2

    ended = []
    window.runner.run_ended.connect(lambda result, error: ended.append(result))
    run_to_end(window)
    assert len(ended) == 2

    model = window.runs_table.table_model
    assert model.rowCount() == 2
    for row, points in enumerate((first, second)):
        result = model.run(row).result
        assert result.mode == "OFFLINE_MANUAL"
        assert result.status == "ok"
        # Replayed at the speed drawn: 0.2 s per point, sampled at h.
        assert result.duration == pytest.approx(0.2 * (len(points) - 1), abs=1e-3)
        assert result.x[0] == pytest.approx(points[0][0], abs=pixel_size(window.canvas))
        assert result.max_error < 1e-6
    assert window.model.pending.strokes == ()
    # Both runs are selected and drawn.
    assert sorted(index.row() for index in window.runs_table.selectionModel().selectedRows()) == [0, 1]
    drawn = window.canvas.overlays.drawn()
    assert [number for number, _, _ in drawn] == [1, 2]
    for row, (_, trace, _) in enumerate(drawn):
        np.testing.assert_array_equal(trace.getData()[0], model.run(row).result.x)


def test_a_stroke_leaving_the_ring_runs_until_there_and_is_kept(make_window, qtbot):
    """POINT_NOT_REACHABLE_ERROR with its partial run; the whole stroke stays in view, marked where the run stopped."""
    clock = DrivenClock()
    window = make_window(clock)
    set_mode(window, "OFFLINE_MANUAL")
    window.controls.speed_combo.setCurrentIndex(window.controls.speed_combo.count() - 1)
    draw(window, clock, [(1.0 + 0.1 * k, 0.0) for k in range(11)], seconds_per_point=0.2)
    with qtbot.waitSignal(window.messages.error_reported, timeout=5000) as reported:
        run_to_end(window)
    assert reported.args[0] == "POINT_NOT_REACHABLE_ERROR"
    result = window.runs_table.table_model.run(0).result
    assert result.status == "POINT_NOT_REACHABLE_ERROR"
    assert len(result) > 100
    assert np.all(np.hypot(result.x - result.dx, result.y - result.dy) < 1.8)
    # The whole stroke stays on view, with a mark where the run stopped.
    reference_x, _ = window.canvas.run_references.getData()
    assert reference_x.max() == pytest.approx(2.0, abs=pixel_size(window.canvas))
    stop_x, _ = window.canvas.stop_markers.getData()
    assert stop_x[0] == pytest.approx(result.x[-1] - result.dx[-1])


def test_moves_handled_in_a_burst_keep_their_own_times(make_window):
    """A busy event loop delivers several moves at once; their own timestamps keep the drawing speed honest."""
    clock = DrivenClock(1.0)
    window = make_window(clock)
    set_mode(window, "OFFLINE_MANUAL")
    canvas = window.canvas
    press(canvas, 1.0, 0.0, timestamp_ms=1000)
    clock.advance(0.2)  # the loop was busy: ten moves made 20 ms apart arrive now, together
    for k in range(1, 11):
        drag_to(canvas, 1.0, 0.01 * k, timestamp_ms=1000 + 20 * k)
    release(canvas, 1.0, 0.1, timestamp_ms=1200)
    stroke = window.model.pending.strokes[0]
    np.testing.assert_allclose(np.diff(stroke.times), 0.02, atol=1e-9)
    assert stroke.times[-1] <= clock.now


def test_a_stroke_drawn_faster_than_vmax_is_flagged_before_run(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    set_mode(window, "OFFLINE_MANUAL")
    draw(window, clock, [(1.0, 0.0), (1.0, 0.1), (1.0, 0.5)], seconds_per_point=0.1)  # 4 m/s at the end
    assert "MAX_SPEED_EXCEEDED_ERROR" in window.statusBar().currentMessage()
    marks_x, marks_y = window.canvas.violation_marker.getData()
    assert len(marks_x) == 1 and 0.1 - 1e-2 <= marks_y[0] <= 0.5
    assert window.commands.run.isEnabled()  # allowed: the run reports the error and keeps its data
    window.controls.vmax_spin.setValue(10.0)
    marks_x, _ = window.canvas.violation_marker.getData()
    assert marks_x is None or len(marks_x) == 0
