"""Given signal: run the report's examples, play them back at speed, stop and pause, keep failed runs."""

from __future__ import annotations

import csv
import math

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QFileDialog

import numpy as np
import pytest

import core
from tests.app.helpers import DrivenClock, choose


def as_fast_as_possible(window) -> None:
    choose(window.controls.speed_combo, math.inf)


def test_example_1_runs_exports_1101_rows_matching_core_simulate(window, qtbot, tmp_path, monkeypatch):
    choose(window.controls.preset_combo, "example1")
    as_fast_as_possible(window)
    assert window.commands.run.isEnabled()
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        qtbot.mouseClick(window.controls.run_button, Qt.MouseButton.LeftButton)

    model = window.runs_table.table_model
    assert model.rowCount() == 1
    assert model.data(model.index(0, 5)) == "ok"
    assert model.data(model.index(0, 2)) == "1,101"
    assert "Run 1 finished: 1,101 samples" in window.statusBar().currentMessage()

    target = tmp_path / "results.csv"
    monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(lambda *args, **kwargs: (str(target), "")))
    window.commands.export_csv.trigger()
    with target.open(newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["run", "t", "q1", "q2", "x", "y", "dx", "dy"]
    assert len(rows) - 1 == 1101

    reference = core.Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, 0.001)
    expected = core.simulate(core.Arm(1.0, 0.8), reference, vmax=1.0)
    written = np.array([[float(cell) for cell in row[1:]] for row in rows[1:]])
    np.testing.assert_array_equal(written, expected.columns())
    assert window.model.runs.unexported_count() == 0


def test_playback_at_1x_follows_the_clock(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.preset_combo, "benchmark")
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    job = window.runner.job
    assert window.runner.timer.isActive()
    for _ in range(30):
        clock.advance(1 / 60)
        window.runner.tick()
    # Half a second of wall time is half a second of simulated time, to within one step.
    assert job.simulated_time == pytest.approx(0.5, abs=0.0011)
    assert job.max_lag == 0.0
    trace_x, _ = window.canvas.trace.getData()
    assert len(trace_x) == len(job.simulator)
    links_x, _ = window.canvas.links.getData()
    assert len(links_x) == 3 and window.canvas.links.isVisible()
    assert len(window.time_plots.curve_data()["dx"][0]) == len(job.simulator)

    choose(window.controls.speed_combo, 2.0)  # locked while running: has no effect on this run
    window.commands.pause.trigger()
    assert window.model.running.paused and not window.runner.timer.isActive()
    clock.advance(5.0)
    window.commands.pause.trigger()
    assert window.runner.timer.isActive()
    clock.advance(0.25)
    window.runner.tick()
    assert job.simulated_time == pytest.approx(0.75, abs=0.0011)

    window.commands.stop.trigger()
    assert not window.runner.is_running and not window.runner.timer.isActive()
    result = window.runs_table.table_model.run(0).result
    assert result.status == "stopped"
    assert len(result) == 751
    assert "stopped" in window.statusBar().currentMessage()


def test_no_plot_computes_at_once_and_shows_the_run_when_done(window, qtbot):
    choose(window.controls.preset_combo, "benchmark")
    choose(window.controls.plot_mode_combo, "NO_PLOT")
    frames = []
    window.runner.frame_ready.connect(frames.append)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()
    result = window.runs_table.table_model.run(0).result
    assert len(result) == 6001 and result.ok
    assert result.max_error <= 1e-8
    # Shown when done: the whole run, on the canvas and in the plots.
    trace_x, _ = window.canvas.trace.getData()
    assert len(trace_x) == 6001
    # All of it given to the plot (which thins what it draws to the pixels it has).
    assert len(window.time_plots.q1_curve.xData) == 6001


def test_a_too_fast_reference_stops_and_keeps_its_partial_run(window, qtbot):
    """MAX_SPEED_EXCEEDED_ERROR, told before the run and in the banner; with vmax fixed the next run is ok."""
    choose(window.controls.preset_combo, "benchmark")
    window.controls.vmax_spin.setValue(5.0)  # the circle moves at 7 m/s
    assert "MAX_SPEED_EXCEEDED_ERROR" in window.check_note.text()  # said over the canvas, in view
    assert window.commands.run.isEnabled()
    as_fast_as_possible(window)
    with qtbot.waitSignal(window.messages.error_reported, timeout=10_000) as reported:
        window.commands.run.trigger()
    assert reported.args[0] == "MAX_SPEED_EXCEEDED_ERROR"
    assert "vmax" in reported.args[1]
    record = window.runs_table.table_model.run(0)
    assert record.result.status == "MAX_SPEED_EXCEEDED_ERROR"
    assert 1 <= len(record.result) < 6001
    assert window.banner.isVisible()
    # The app keeps working: fix vmax and run again.
    window.controls.vmax_spin.setValue(100.0)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()
    assert window.runs_table.table_model.run(1).result.ok
    assert not window.banner.isVisible()


def test_a_first_point_outside_the_ring_is_told_before_any_step(window, qtbot):
    window.controls.x_edit.setText("2.5 + 0*t")
    assert window.commands.run.isEnabled()
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        window.commands.run.trigger()
    assert reported.args[0] == "FIRST_POINT_NOT_REACHABLE_ERROR"
    # The run is a row all the same, with no samples and the error as its status, as every run that cannot start.
    table = window.runs_table.table_model
    assert table.rowCount() == 1
    assert len(table.run(0).result) == 0 and table.run(0).result.status == "FIRST_POINT_NOT_REACHABLE_ERROR"
    assert not window.runner.is_running


def test_selecting_a_run_shows_it_on_the_canvas_and_time_plots(window, qtbot):
    as_fast_as_possible(window)
    for preset in ("example1", "line"):
        choose(window.controls.preset_combo, preset)
        with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
            window.commands.run.trigger()
    window.runs_table.selectRow(0)
    first = window.runs_table.table_model.run(0).result
    trace_x, _ = window.canvas.trace.getData()
    np.testing.assert_array_equal(trace_x, first.x)
    reference_x, _ = window.canvas.run_references.getData()
    np.testing.assert_allclose(reference_x, 0.6 * np.cos(first.t), atol=1e-12)
    plotted_t, plotted_dx = window.time_plots.curve_data()["dx"]
    np.testing.assert_array_equal(plotted_dx, first.dx)
    window.runs_table.selectRow(1)
    np.testing.assert_array_equal(
        window.time_plots.curve_data()["q2"][1], window.runs_table.table_model.run(1).result.q2
    )


def test_at_launch_the_given_signal_is_previewed_and_described(window):
    # The window draws the model as it is when it opens, not only after the first change.
    x, y = window.canvas.pending_references.getData()
    assert x is not None and len(x) == 1101
    assert np.hypot(x, y) == pytest.approx(0.6)
    assert window.controls.reference_info.text().startswith("1,101 samples over 1.1 s")
    assert window.commands.run.isEnabled()


def test_a_path_left_of_the_base_starts_with_q1_within_pi(window, qtbot):
    """twolink 0.1 started this run at q1 = 3.82 rad (2π off the original's atan2); its readout said so too."""
    window.controls.x_edit.setText("-1.2 + 0*t")
    window.controls.y_edit.setText("0.05 + 0*t")
    as_fast_as_possible(window)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()
    run = window.runs_table.table_model.run(0).result
    assert run.ok
    assert run.q1[0] == pytest.approx(-2.461091666693819, abs=1e-12)
    assert np.all((-math.pi < run.q1) & (run.q1 <= math.pi))
