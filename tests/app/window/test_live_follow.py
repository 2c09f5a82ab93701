"""Live follow with a scripted mouse path on a clock the test drives."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tests.app.helpers import (
    DrivenClock,
    curve_length,
    drag_right_until_the_run_ends,
    drag_to,
    pixel_size,
    press,
    release,
)

FRAME = 1 / 60


@pytest.fixture
def live_window(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    combo = window.controls.mode_combo
    combo.setCurrentIndex(combo.findData("ONLINE"))
    window.controls.vmax_spin.setValue(1.0)
    return window, clock


def frame(window, clock, to=None) -> float:
    """One display frame: time passes, the cursor may move (button held), the loop ticks; returns |δ| now."""
    clock.advance(FRAME)
    if to is not None:
        drag_to(window.canvas, *to)
    window.runner.tick()
    job = window.runner.job
    latest = job.simulator.latest()
    return math.hypot(latest[5], latest[6])


def test_live_follow_lags_behind_a_fast_drag_then_converges(live_window):
    window, clock = live_window
    canvas = window.canvas
    assert not window.commands.run.isEnabled()
    assert "press and drag inside the ring" in window.statusBar().currentMessage()

    press(canvas, 1.0, 0.0)
    assert window.runner.is_running and window.runner.timer.isActive()
    pixel = pixel_size(canvas)
    # Placed at the inverse kinematics of the pressed point at once.
    links_x, links_y = canvas.links.getData()
    assert canvas.links.isVisible()
    assert (links_x[-1], links_y[-1]) == pytest.approx((1.0, 0.0), abs=pixel)
    # Slowly (0.3 m/s, under vmax): the arm stays on the cursor.
    slow_errors = [frame(window, clock, (1.0, 0.005 * k)) for k in range(1, 31)]
    assert max(slow_errors) < 1e-6
    # The cursor rests: frames keep pushing it, and the arm stays put on it.
    for _ in range(5):
        assert frame(window, clock) < 1e-6
    # A jump of 0.45 m in one frame (27 m/s): the arm, clipped at vmax, falls behind...
    start_y = window.runner.job.simulator.latest()[4]
    jump_errors = [frame(window, clock, (1.0, 0.6))]
    jump_errors += [frame(window, clock) for _ in range(89)]
    assert jump_errors[0] > 0.3
    tip_y = window.runner.job.simulator.rows(0)[:, 4]
    # ...moving at most vmax (plus the gain's pull), and then catches up.
    assert np.max(np.diff(tip_y)) / window.model.parameters.h < 1.0 + 10.0 * 0.46
    assert tip_y[-1] > start_y + 0.4
    assert jump_errors[-1] < 1e-5
    assert all(later <= earlier + 1e-12 for earlier, later in itertools.pairwise(jump_errors[10:]))
    # The canvas shows the cursor path in red and the arm following it.
    stroke_x, stroke_y = canvas.stroke_curve.getData()
    assert stroke_y[-1] == pytest.approx(0.6, abs=pixel)
    links_x, links_y = canvas.links.getData()
    assert links_y[-1] == pytest.approx(0.6, abs=pixel + 1e-5)

    release(canvas, 1.0, 0.6)
    assert not window.runner.is_running
    assert not window.runner.timer.isActive()
    record = window.runs_table.table_model.run(0)
    result = record.result
    assert result.mode == "ONLINE" and result.status == "ok"
    assert result.t[0] == 0.0
    assert result.duration == pytest.approx(125 * FRAME, abs=window.model.parameters.h)
    assert "Run 1 finished" in window.statusBar().currentMessage()
    # The run is shown: its reference (the cursor path) and its trace.
    reference_y = window.canvas.run_references.getData()[1]
    assert reference_y[-1] == pytest.approx(0.6, abs=pixel)


def test_a_drag_out_of_the_ring_ends_the_run_and_keeps_the_data(live_window, qtbot):
    """POINT_NOT_REACHABLE_ERROR in the banner; moves after the end change nothing and a new press runs again."""
    window, clock = live_window
    canvas = window.canvas
    press(canvas, 1.0, 0.5)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        drag_right_until_the_run_ends(window, clock, 1.0, 0.5, frames=199)
    assert reported.args[0] == "POINT_NOT_REACHABLE_ERROR"
    assert not window.runner.is_running and not window.runner.timer.isActive()
    result = window.runs_table.table_model.run(0).result
    assert result.status == "POINT_NOT_REACHABLE_ERROR"
    assert len(result) > 100
    reference_r = np.hypot(result.x - result.dx, result.y - result.dy)
    assert reference_r[-1] < 1.8 and reference_r[-1] > 1.75
    assert "POINT_NOT_REACHABLE_ERROR" in window.banner.text_label.text()
    # Moves and the release after the end change nothing.
    drag_to(canvas, 1.9, 0.5)
    release(canvas, 1.9, 0.5)
    assert window.runs_table.table_model.rowCount() == 1
    # Press again for the next run.
    clock.advance(1.0)
    press(canvas, 0.8, 0.8)
    assert window.runner.is_running
    frame(window, clock, (0.8, 0.81))
    release(canvas, 0.8, 0.81)
    assert window.runs_table.table_model.rowCount() == 2
    assert window.runs_table.table_model.run(1).result.ok


def test_a_press_outside_the_ring_starts_nothing(live_window, qtbot):
    window, clock = live_window
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        press(window.canvas, 1.85, 0.0)
    assert reported.args[0] == "FIRST_POINT_NOT_REACHABLE_ERROR"
    assert not window.runner.is_running
    drag_to(window.canvas, 1.0, 0.0)
    release(window.canvas, 1.0, 0.0)
    assert window.runs_table.table_model.rowCount() == 0


def test_live_follow_at_h_1e_5_keeps_up_with_euler(live_window):
    window, clock = live_window
    window.controls.h_spin.setValue(1e-5)
    window.controls.solver_combo.setCurrentIndex(window.controls.solver_combo.findData("euler"))
    press(window.canvas, 1.0, 0.0)
    for k in range(1, 31):
        frame(window, clock, (1.0, 0.004 * k))
    job = window.runner.job
    assert job.simulated_time == pytest.approx(30 * FRAME, abs=1e-4)
    release(window.canvas, 1.0, 0.12)
    result = window.runs_table.table_model.run(0).result
    assert len(result) == pytest.approx(30 * FRAME / 1e-5 + 1, abs=2)
    # What was drawn stays bounded however many samples the run has.
    assert len(window.canvas.trace.getData()[0]) <= 40_001


def test_a_steady_drag_under_vmax_is_tracked_exactly(live_window):
    """Mouse events (125 Hz) and frames (60 Hz) interleave; a drag at 0.6 m/s must not look faster than it is."""
    window, clock = live_window
    canvas = window.canvas
    pixel = pixel_size(canvas)
    start = clock.now
    press(canvas, 1.0, 0.0)
    next_event, next_frame = 0.008, FRAME
    while min(next_event, next_frame) < 1.0:
        if next_event <= next_frame:
            clock.now = start + next_event
            # Whole pixels, as a real mouse reports: 0.6 m/s along y.
            drag_to(canvas, 1.0, round(0.6 * next_event / pixel) * pixel)
            next_event += 0.008
        else:
            clock.now = start + next_frame
            window.runner.tick()
            next_frame += FRAME
    rows = window.runner.job.simulator.rows(0)
    # Pixel steps make the speed uneven, but it stays well under vmax: the arm is never clipped behind.
    assert np.max(np.hypot(rows[:, 5], rows[:, 6])) < 1e-6
    assert window.runner.job.max_lag < 0.010


def test_a_drag_after_an_error_is_recorded_where_it_was_dragged(live_window):
    """Nothing moves under the held button, and the error's banner goes at the release, not under it."""
    from PySide6.QtWidgets import QApplication

    window, clock = live_window
    canvas = window.canvas
    # A drag out of the ring ends the run with POINT_NOT_REACHABLE_ERROR: the banner shows it.
    press(canvas, 1.2, 0.0)
    for k in range(1, 40):
        clock.advance(FRAME)
        drag_to(canvas, 1.2 + 0.03 * k, 0.0)
        window.runner.tick()
        QApplication.processEvents()
        if not window.runner.is_running:
            break
    release(canvas, 2.4, 0.0)
    QApplication.processEvents()
    assert window.banner.isVisible() and window.banner.code == "POINT_NOT_REACHABLE_ERROR"
    # Press again and drag right along y = 0, the event loop running between moves as it does for a user.
    geometry, view = canvas.geometry(), canvas.getPlotItem().getViewBox().viewRange()
    press(canvas, 1.0, 0.0)
    QApplication.processEvents()
    for k in range(1, 31):
        clock.advance(FRAME)
        drag_to(canvas, 1.0 + 0.01 * k, 0.0)
        window.runner.tick()
        QApplication.processEvents()
        assert canvas.geometry() == geometry and canvas.getPlotItem().getViewBox().viewRange() == view
    cursor = window.runner.job.simulator.cursor_samples
    release(canvas, 1.3, 0.0)
    while window.runner.is_running:
        clock.advance(FRAME)
        window.runner.tick()
    QApplication.processEvents()
    # The banner went at the release, not under the held button.
    assert not window.banner.isVisible()
    pixel = pixel_size(canvas)
    assert np.max(np.abs(cursor[:, 2])) <= pixel  # y* stayed on the dragged line y = 0
    assert cursor[0, 1] == pytest.approx(1.0, abs=pixel) and cursor[-1, 1] == pytest.approx(1.3, abs=pixel)


# --------------------------------------------------------------------------- after the release: the catch-up
def flick(window, clock, hold_frames: int = 0) -> float:
    """Press at (1, 0), flick up to (1, 0.6) in six frames (6 m/s, vmax 1), hold, release there; |δ| at the release."""
    canvas = window.canvas
    press(canvas, 1.0, 0.0)
    for k in range(1, 7):
        frame(window, clock, (1.0, 0.1 * k))
    for _ in range(hold_frames):
        frame(window, clock)
    release(canvas, 1.0, 0.6)
    latest = window.runner.job.simulator.latest()
    return math.hypot(latest[5], latest[6])


def watch_the_catch_up(window, clock, frames: int = 100) -> list[tuple[int, float, float]]:
    """Frames until the run ends: per frame while it runs, (trace points drawn, tip y of the links drawn, |δ|)."""
    seen = []
    for _ in range(frames):
        if not window.runner.is_running:
            break
        clock.advance(FRAME)
        window.runner.tick()
        if window.runner.is_running:
            latest = window.runner.job.simulator.latest()
            seen.append(
                (
                    len(window.canvas.trace.getData()[0]),
                    float(window.canvas.links.getData()[1][-1]),
                    math.hypot(latest[5], latest[6]),
                )
            )
    return seen


def test_after_a_fast_flick_the_arm_is_seen_catching_up(live_window):
    """Frame by frame until the time bound of 5/K after the release, the lag decaying as e^(−Kt)."""
    from core.live import CATCH_UP_TOLERANCE
    from core.session import replay_run

    window, clock = live_window
    lag = flick(window, clock)
    assert lag > 0.3
    # Released far behind: the run goes on, animated with the frame clock.
    assert window.runner.is_running and window.runner.job.released
    released_at = window.runner.job.simulator.time
    seen = watch_the_catch_up(window, clock)
    assert not window.runner.is_running and window.model.running is None
    # 5/K = 0.5 s at K = 10: about 30 frames, each drawing more trace and moving the arm up toward the release point.
    assert 25 <= len(seen) <= 31
    traces, tips, errors = zip(*seen, strict=True)
    assert all(later > earlier for earlier, later in itertools.pairwise(traces))
    assert all(later > earlier for earlier, later in itertools.pairwise(tips))
    assert all(later < earlier for earlier, later in itertools.pairwise(errors))
    run = window.runs_table.table_model.run(0)
    result = run.result
    assert result.ok and result.t[-1] == pytest.approx(released_at + 0.5, abs=window.model.parameters.h)
    # The lag decays as e^(-K t): 5 time constants leave 0.7 % of it, not yet 1e-6 m.
    assert CATCH_UP_TOLERANCE < result.error_norm[-1] < 0.01 * lag
    assert "Run 1 finished" in window.statusBar().currentMessage()
    # The session record catches up too, and replays the run bit for bit.
    assert run.record.catch_up
    assert replay_run(run.record).columns().tobytes() == result.columns().tobytes()


def test_a_flick_held_until_the_arm_is_close_ends_caught_up(live_window):
    """Its catch-up ends before the time bound, with |δ| below CATCH_UP_TOLERANCE."""
    from core.live import CATCH_UP_TOLERANCE

    window, clock = live_window
    lag = flick(window, clock, hold_frames=56)  # 0.93 s more: the lag decays to ~2e-5 m
    assert 1e-5 < lag < 1e-3
    assert window.runner.is_running
    seen = watch_the_catch_up(window, clock)
    assert 3 <= len(seen) < 28  # ended before the time bound
    result = window.runs_table.table_model.run(0).result
    assert result.ok and result.error_norm[-1] < CATCH_UP_TOLERANCE <= result.error_norm[-2]


def test_a_press_during_a_catch_up_ends_it_and_starts_the_next(live_window):
    """The run catching up is computed to its end at once and recorded whole; the next starts at the press."""
    from core.session import replay_run

    window, clock = live_window
    canvas = window.canvas
    flick(window, clock)
    released_at = window.runner.job.simulator.time
    first_job = window.runner.job
    watch_the_catch_up(window, clock, frames=5)
    assert window.runner.is_running and window.runs_table.table_model.rowCount() == 0
    clock.advance(FRAME)
    press(canvas, 0.8, 0.8)
    # The first run was computed to its end at once and recorded whole: the same run as one watched to the end.
    assert window.runs_table.table_model.rowCount() == 1
    first = window.runs_table.table_model.run(0)
    assert first.result.ok and first.result.t[-1] == pytest.approx(released_at + 0.5, abs=1e-9)
    assert replay_run(first.record).columns().tobytes() == first.result.columns().tobytes()
    assert first_job.finished
    # The new run started at the new press, on a cleared canvas, and follows the held button.
    job = window.runner.job
    assert job is not first_job and window.runner.is_running and window.model.running.number == 2
    assert window.model.running.job is job
    assert job.simulator.cursor_samples[0, 1:] == pytest.approx((0.8, 0.8), abs=pixel_size(canvas))
    assert curve_length(canvas.trace) <= 1
    for k in range(1, 11):
        frame(window, clock, (0.8 + 0.003 * k, 0.8))
    release(canvas, 0.83, 0.8)
    watch_the_catch_up(window, clock)
    assert window.runs_table.table_model.rowCount() == 2
    second = window.runs_table.table_model.run(1).result
    assert second.ok and len(second) > 150 and second.t[0] == 0.0
    assert second.x[-1] == pytest.approx(0.83, abs=pixel_size(canvas) + 1e-6)


def test_stop_during_the_catch_up_ends_the_run_where_it_is(live_window):
    from core.session import replay_run

    window, clock = live_window
    flick(window, clock)
    released_at = window.runner.job.simulator.time
    watch_the_catch_up(window, clock, frames=10)
    samples = len(window.runner.job.simulator)
    window.stop()
    assert not window.runner.is_running
    run = window.runs_table.table_model.run(0)
    result = run.result
    assert result.status == "stopped" and len(result) == samples
    assert released_at + 0.15 < result.t[-1] < released_at + 0.2
    assert "while the arm caught up" in result.message
    assert run.record.catch_up and run.record.stopped_after == samples
    assert replay_run(run.record).columns().tobytes() == result.columns().tobytes()
