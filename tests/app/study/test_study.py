"""Simulation → Study… end to end with real events: typed range, Run study, the plot against simulate(), a clicked point
opened as a run, Cancel mid-study, and a study saved in a session and replayed when it opens."""

from __future__ import annotations

import json
import math

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

import numpy as np
import pytest

from app.model.studies import axis_floor, point_tip, study_points
from core import COLUMNS, Mode, Solver
from core.session import RunRecord
from core.study import Study, StudyRecord, same_summary
from core.summary import RunSummary, summarize
from core.vocabulary import RunStatus
from tests.app.helpers import SteppingClock, choose, open_from, save_to
from tests.app.study.helpers import (
    PaintedTexts,
    move_over,
    open_study_dialog,
    plotted_points,
    run_typed_study,
    simulated_alone,
    type_into,
)


def test_a_typed_study_plots_each_run_as_simulate_summarises_it(make_window, qtbot):
    """One point per run at (value, log10 max |δ|) in its status's item; a clicked point opens that run."""
    window = make_window()
    choose(window.controls.solver_combo, Solver.EULER)
    run_typed_study(window, qtbot, "gain", "1", "3000", "12")
    dialog = window.studies.dialog
    record = window.files.shelf.latest
    assert record is not None and record.complete and len(record.summaries) == 12
    assert record.study.parameter == "gain" and record.study.values == tuple(np.linspace(1, 3000, 12))
    base = record.study.base
    assert base.parameters.solver is Solver.EULER and base.mode is Mode.GIVEN
    # Each run is the panel's run with its gain: its summary is simulate's, bit for bit (Euler), on a sample.
    for index in (0, 5, 11):
        expected = summarize(simulated_alone(record.study.record(index)), record.study.tolerance)
        assert same_summary(record.summaries[index], expected)
    assert record.study.tolerance == 0.001  # the dialog's settling tolerance
    statuses = {str(line.status) for line in record.summaries}
    assert statuses == {"ok", "UNSTABLE_INTEGRATION_ERROR"}  # K h > 2 is beyond Euler's limit
    # The plot: every run a point at (log10 gain, log10 max |δ|), both spanning decades, in its status's item, the
    # legend naming the statuses.
    points = plotted_points(dialog.plot)
    assert study_points(record, "max_error").log_x and dialog.plot.getAxis("bottom").logMode
    assert dialog.plot.getAxis("left").logMode
    assert sorted(points) == list(range(12))
    for index, (x, y, status) in points.items():
        line = record.summaries[index]
        assert x == pytest.approx(math.log10(record.study.values[index]), rel=0, abs=1e-12)
        assert status == str(line.status)
        assert y == pytest.approx(math.log10(line.max_error), rel=0, abs=1e-12)
    legend = [label.text for _, label in dialog.plot.legend.items]
    assert any("ok" in text for text in legend) and any("UNSTABLE_INTEGRATION_ERROR" in text for text in legend)
    assert "every run" in dialog.note.text() and "Study of gain" in window.statusBar().currentMessage()

    # Hovering a point tells its value, status and max |δ| (then every other figure).
    chosen = 3
    pixel = dialog.plot.point_pixel(chosen)
    move_over(dialog.plot, pixel)
    tip = dialog.plot.getPlotItem().getViewBox().toolTip()
    assert f"gain = {record.study.values[chosen]:g}" in tip and "status: ok" in tip
    assert f"max |δ| (m): {record.summaries[chosen].max_error:.4g} m" in tip

    # A real click on that point opens its run in the runs table, equal to simulate's.
    before = len(window.model.runs)
    qtbot.mouseClick(dialog.plot.viewport(), Qt.MouseButton.LeftButton, pos=pixel)
    assert len(window.model.runs) == before + 1
    opened = window.model.runs[before]
    assert window.model.selection.numbers == (opened.number,)
    expected = simulated_alone(record.study.record(chosen))
    for name in COLUMNS:
        assert np.array_equal(getattr(opened.result, name), getattr(expected, name)), name
    assert opened.record is not None and opened.record.parameters.gain == record.study.values[chosen]
    assert window.runs_table.model().rowCount() == before + 1


def test_the_dialog_says_to_switch_mode_or_which_field_is_wrong(make_window, qtbot):
    """Drawn strokes need Given signal; a panel or study field in error is named, and nothing runs."""
    window = make_window()
    dialog = open_study_dialog(window, qtbot)
    choose(window.controls.mode_combo, Mode.DRAWN)
    assert "switch the mode to Given signal" in dialog.note.text()
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    assert window.studies.work is None and "switch the mode to Given signal" in dialog.note.text()
    choose(window.controls.mode_combo, Mode.GIVEN)
    window.controls.x_edit.setText("0.6*cos(")
    QApplication.processEvents()
    assert dialog.note.text().startswith("Fix the panel first:")
    window.controls.x_edit.setText("0.6*cos(t)")
    QApplication.processEvents()
    type_into(qtbot, dialog.count_edit, "many")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    assert "Count: 'many' must be a whole number of runs from 1 to 10,000" in dialog.note.text()
    type_into(qtbot, dialog.count_edit, "3")
    type_into(qtbot, dialog.from_edit, "-5")
    qtbot.keyClick(dialog.from_edit, Qt.Key.Key_Return)  # Enter runs the study too
    assert "values[0] (-5.0) is not a valid gain: gain must be greater than 0" in dialog.note.text()
    assert window.files.shelf.latest is None


def test_cancel_mid_study_keeps_the_runs_done(make_window, qtbot):
    window = make_window(SteppingClock(0.1))
    dialog = open_study_dialog(window, qtbot)
    type_into(qtbot, dialog.count_edit, "3000")
    type_into(qtbot, dialog.to_edit, "50")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    work = window.studies.work
    assert work is not None and not work.done
    assert not dialog.run_button.isEnabled() and dialog.cancel_button.isEnabled()
    work.step()
    work.step()
    assert window.long_work.indicator.isVisible()  # the status bar's progress bar and Cancel
    assert dialog.note.text().startswith("Ran ") and "of 3,000 runs" in dialog.note.text()
    done = len(work.summaries)
    assert 0 < done < 3000
    painted = PaintedTexts(dialog.note)
    qtbot.mouseClick(dialog.cancel_button, Qt.MouseButton.LeftButton)
    # "Cancelling…" is painted as the click is taken, then the study stops, no further run done.
    assert painted.texts and painted.texts[0].startswith("Cancelling…")
    assert window.studies.work is None and window.model.work is None
    record = window.files.shelf.latest
    assert record is not None and not record.complete and len(record.summaries) == done
    assert "(cancelled)" in window.statusBar().currentMessage()
    assert dialog.run_button.isEnabled() and not dialog.cancel_button.isEnabled()
    assert len(plotted_points(dialog.plot)) == done


def test_a_study_saved_in_a_session_is_replayed_when_it_opens(make_window, qtbot, monkeypatch, tmp_path):
    window = make_window()
    choose(window.controls.solver_combo, Solver.EULER)
    run_typed_study(window, qtbot, "vmax", "0.2", "2", "6")
    record = window.files.shelf.latest
    assert record is not None and len({line.status for line in record.summaries}) > 1  # slow ones exceed vmax
    path = tmp_path / "study.json"
    save_to(monkeypatch, path)
    assert window.files.save_session()
    assert "1 study" in window.statusBar().currentMessage()
    document = json.loads(path.read_text(encoding="utf-8"))
    assert document["version"] == 4 and document["studies"][0]["parameter"] == "vmax"

    fresh = make_window()
    open_from(monkeypatch, path)
    fresh.commands.open_session.trigger()
    qtbot.waitUntil(lambda: fresh.model.work is None and fresh.files.shelf.latest is not None, timeout=20_000)
    assert fresh.files.shelf.latest == record
    assert "Replayed 1 study of study.json: each reproduced its saved summaries" in fresh.statusBar().currentMessage()
    dialog = open_study_dialog(fresh, qtbot)
    assert len(plotted_points(dialog.plot)) == 6


def test_opening_a_session_says_when_a_study_replays_differently(make_window, qtbot, monkeypatch, tmp_path):
    window = make_window()
    run_typed_study(window, qtbot, "l2", "0.5", "0.9", "3")
    path = tmp_path / "changed.json"
    save_to(monkeypatch, path)
    assert window.files.save_session()
    document = json.loads(path.read_text(encoding="utf-8"))
    document["studies"][0]["summaries"]["max_error"][1] *= 2
    path.write_text(json.dumps(document), encoding="utf-8")
    fresh = make_window()
    open_from(monkeypatch, path)
    fresh.commands.open_session.trigger()
    qtbot.waitUntil(lambda: fresh.model.work is None and fresh.files.shelf.latest is not None, timeout=20_000)
    assert "study 1 run 2 replayed differently from the saved summary" in fresh.statusBar().currentMessage()
    # The window keeps what the replay computed, which is what the study's runs give today.
    assert fresh.files.shelf.latest == window.files.shelf.latest


def test_a_point_at_zero_error_is_drawn_at_the_floor_and_said_so() -> None:
    base = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0, 0.1, l1=1, l2=0.8, vmax=1, h=0.01)
    zero = RunSummary(RunStatus.OK, 11, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    small, large = (RunSummary(RunStatus.OK, 11, 1.0, error, error, 0.0, error, 1.0) for error in (1e-9, 1e-6))
    spread = StudyRecord(Study(base, "gain", (1.0, 2.0, 3.0)), (zero, small, large))
    points = study_points(spread, "max_error")
    assert points.log_y and not points.log_x and points.floor == pytest.approx(1e-10) == axis_floor([0.0, 1e-9], True)
    assert points.at_floor == {0} and points.y == pytest.approx((-10.0, -9.0, -6.0))
    assert "max |δ| (m): 0 m (drawn at the axis floor)" in point_tip(spread.study, 0, zero, "max_error", True)
    assert "max |δ| (m): 1e-09 m\n" in point_tip(spread.study, 1, small, "max_error")
    # Within a decade the axis is linear: zero is drawn at zero.
    close = StudyRecord(Study(base, "gain", (1.0, 2.0)), (zero, small))
    assert not study_points(close, "max_error").log_y and study_points(close, "max_error").y == (0.0, 1e-9)
