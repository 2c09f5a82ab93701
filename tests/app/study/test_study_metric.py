"""The Study dialog's metric (studyMetricCombo) with real events: each metric plotted as simulate() gives it, its axis,
the settling tolerance typed, and every figure in a point's tooltip."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt

import pytest

from app.model.studies import METRIC_CHOICES
from core import Solver
from core.summary import METRICS, summarize
from tests.app.helpers import choose, edit, start_combo
from tests.app.helpers import type_into as type_in_panel
from tests.app.study.helpers import (
    move_over,
    open_study_dialog,
    pick,
    plotted_points,
    run_typed_study,
    simulated_alone,
    type_into,
)


def offset_window(make_window, qtbot):
    """A window whose Given signal starts 0.1 m off its path, with Euler: the metrics then differ run by run."""
    window = make_window()
    choose(window.controls.solver_combo, Solver.EULER)
    choose(start_combo(window), "offset")
    type_in_panel(qtbot, edit(window, "startDxEdit"), "0.1")
    type_in_panel(qtbot, edit(window, "startDyEdit"), "0")
    assert window.model.parameters.start.pose().offset == (0.1, 0.0)
    return window


def test_each_metric_is_plotted_as_simulate_gives_it(make_window, qtbot):
    window = offset_window(make_window, qtbot)
    run_typed_study(window, qtbot, "gain", "1", "100", "6")
    dialog = window.studies.dialog
    record = window.files.shelf.latest
    assert record is not None and record.complete
    expected = [summarize(simulated_alone(record.study.record(index)), record.study.tolerance) for index in range(6)]
    assert [name for name, _ in METRIC_CHOICES] == list(METRICS)
    for metric, label in METRIC_CHOICES:
        pick(qtbot, dialog.metric_combo, metric)
        assert dialog.chosen_metric == metric and dialog.plot.shown_metric == metric
        axis = dialog.plot.getAxis("left")
        assert axis.labelText.startswith(label.split(" (")[0])
        figures = [getattr(line, metric) for line in expected]
        found = [value for value in figures if not math.isnan(value)]
        log = min(found) > 0 and max(found) > 10 * min(found)
        assert axis.logMode == log, metric
        floor = dialog.plot.points.floor
        for index, (_, y, _) in plotted_points(dialog.plot).items():
            # A run that never settles (K = 1 within the signal's 1.1 s) is drawn at the axis floor.
            value = floor if math.isnan(figures[index]) else figures[index]
            assert (index in dialog.plot.points.at_floor) == math.isnan(figures[index])
            assert y == pytest.approx(math.log10(value) if log else value, rel=1e-12), metric
    assert math.isnan(expected[0].settling_time)  # drawn at the floor above
    # Max |δ| is the offset itself for every gain (the flat line of the issue); the other figures fall with K.
    assert {round(line.max_error, 12) for line in expected} == {0.1}
    assert expected[-1].settling_time < expected[1].settling_time and expected[-1].rms_error < expected[0].rms_error
    assert expected[-1].max_joint_rate > expected[0].max_joint_rate


def test_settling_time_is_to_the_typed_tolerance(make_window, qtbot):
    window = offset_window(make_window, qtbot)
    dialog = open_study_dialog(window, qtbot)
    pick(qtbot, dialog.metric_combo, "settling_time")
    type_into(qtbot, dialog.tolerance_edit, "0.0001")
    run_typed_study(window, qtbot, "gain", "10", "40", "4")
    record = window.files.shelf.latest
    assert record is not None and record.study.tolerance == 1e-4
    assert dialog.plot.getAxis("left").labelText == "settling time (s)<br>to |δ| &lt; 0.0001 m"
    for index, (_, y, _) in plotted_points(dialog.plot).items():
        alone = summarize(simulated_alone(record.study.record(index)), 1e-4)
        # δ dies out as 0.1 e^(-K t): inside 1e-4 m from about ln(1000) / K.
        assert alone.settling_time == pytest.approx(math.log(1000) / record.study.values[index], rel=0.05)
        assert record.summaries[index].settling_time == alone.settling_time == y  # within a decade: a linear axis
    chosen = 2
    move_over(dialog.plot, dialog.plot.point_pixel(chosen))
    tip = dialog.plot.getPlotItem().getViewBox().toolTip()
    line = record.summaries[chosen]
    assert tip.splitlines()[:3] == [
        f"gain = {record.study.values[chosen]:g}",
        "status: ok",
        f"settling time to |δ| < 0.0001 m (s): {line.settling_time:.4g} s",
    ]
    for text in (
        f"max |δ| (m): {line.max_error:.4g} m",
        f"RMS |δ| (m): {line.rms_error:.4g} m",
        f"final |δ| (m): {line.final_error:.4g} m",
        f"largest joint rate (rad/s): {line.max_joint_rate:.4g} rad/s",
    ):
        assert text in tip


def test_a_bad_tolerance_is_named_a_blank_one_is_2_percent(make_window, qtbot):
    window = offset_window(make_window, qtbot)
    dialog = open_study_dialog(window, qtbot)
    type_into(qtbot, dialog.tolerance_edit, "-1")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    assert "Tolerance: the settling tolerance must be greater than 0" in dialog.note.text()
    assert window.studies.work is None and window.files.shelf.latest is None
    dialog.tolerance_edit.clear()
    run_typed_study(window, qtbot, "gain", "5", "10", "2")
    record = window.files.shelf.latest
    assert record is not None and record.study.tolerance is None
    pick(qtbot, dialog.metric_combo, "settling_time")
    assert dialog.plot.getAxis("left").labelText == "settling time (s)<br>to |δ| &lt; 2 % of |δ0|"
