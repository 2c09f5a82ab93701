"""Two-parameter studies as a map, with real events: the cells against simulate(), failed cells in their status's
colour with Euler's K·h = 2 as their edge, the colour bar, hover and click on a cell, cells drawn as they come, and
a map saved in a session and replayed."""

from __future__ import annotations

import math

from PySide6.QtCore import QPointF, Qt

import numpy as np
import pytest

from app.model.studies import status_colour
from app.model.study_map import rgba
from core import Solver
from core.summary import summarize
from tests.app.helpers import SteppingClock, choose
from tests.app.study.helpers import move_over, open_study_dialog, pick, reopened, simulated_alone, type_into

GAINS = (100.0, 400.0, 700.0, 1000.0)
STEPS = (0.001, 0.002, 0.003, 0.004)


def type_grid(qtbot, dialog, count: str = "4", second_count: str = "4") -> None:
    """gain from 100 to 1000 across h from 0.001 to 0.004, typed into the dialog."""
    pick(qtbot, dialog.parameter_combo, "gain")
    type_into(qtbot, dialog.from_edit, "100")
    type_into(qtbot, dialog.to_edit, "1000")
    type_into(qtbot, dialog.count_edit, count)
    pick(qtbot, dialog.second_combo, "h")
    assert dialog.second_from_edit.isEnabled()
    type_into(qtbot, dialog.second_from_edit, "0.001")
    type_into(qtbot, dialog.second_to_edit, "0.004")
    type_into(qtbot, dialog.second_count_edit, second_count)


def run_grid(window, qtbot):
    choose(window.controls.solver_combo, Solver.EULER)
    dialog = open_study_dialog(window, qtbot)
    assert not dialog.second_from_edit.isEnabled()  # no second parameter yet: its range is off
    type_grid(qtbot, dialog)
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: window.studies.work is None, timeout=30_000)
    return dialog


def test_a_grid_is_a_map_with_failed_cells_in_their_colour(make_window, qtbot):
    window = make_window()
    dialog = run_grid(window, qtbot)
    record = window.files.shelf.latest
    study = record.study
    assert record.complete and study.is_grid and study.shape == (4, 4)
    assert study.values == pytest.approx(GAINS) and study.second_values == pytest.approx(STEPS)
    assert dialog.views.currentWidget() is dialog.map and dialog.shown_record is record
    cells = dialog.map.cells
    image, overlay = dialog.map.image.image, dialog.map.overlay.image
    assert image.shape == (4, 4) and overlay.shape == (4, 4, 4)
    expected = np.full((4, 4), np.nan)
    for index in range(16):
        i, j = study.cell(index)
        alone = summarize(simulated_alone(study.record(index)), study.tolerance)
        assert record.summaries[index] == alone
        gain, h = study.values[i], study.second_values[j]
        # Euler's stability limit K h = 2: the cells beyond it failed, and are drawn in their status's colour.
        assert alone.status.failed == (gain * h > 2.0), (gain, h)
        if alone.status.failed:
            assert tuple(overlay[i, j]) == rgba(status_colour(alone.status)) and math.isnan(image[i, j])
        else:
            assert overlay[i, j, 3] == 0
            expected[i, j] = alone.max_error
    log = cells.log
    drawn = np.log10(expected) if log else expected
    assert np.allclose(image, drawn, equal_nan=True, rtol=1e-12, atol=0)
    finite = drawn[np.isfinite(drawn)]
    assert dialog.map.bar.levels() == pytest.approx((finite.min(), finite.max()))
    beyond = sum(1 for gain in GAINS for h in STEPS if gain * h > 2.0)
    assert beyond == 4 and f"UNSTABLE_INTEGRATION_ERROR ({beyond})" in dialog.map.legend_label.text()
    assert dialog.map.view.getAxis("bottom").labelText == "gain K (1/s)"
    assert dialog.map.view.getAxis("left").labelText == "time step h (s)"

    # The metric chosen redraws the map: RMS |δ| now, the colour bar saying so.
    pick(qtbot, dialog.metric_combo, "rms_error")
    ok = [(study.cell(k), line.rms_error) for k, line in enumerate(record.summaries) if not line.status.failed]
    for (i, j), rms in ok:
        assert dialog.map.image.image[i, j] == pytest.approx(math.log10(rms) if dialog.map.cells.log else rms)
    assert dialog.map.bar.getAxis("left").labelText == "RMS |δ| (m)"


def test_hovering_a_cell_tells_its_run_a_click_opens_it(make_window, qtbot):
    window = make_window()
    dialog = run_grid(window, qtbot)
    record = window.files.shelf.latest
    chosen = 9  # gain 700, h 0.002: K h = 1.4
    assert record.study.settings(chosen) == (("gain", 700.0), ("h", 0.002))
    pixel = dialog.map.cell_pixel(chosen)
    move_over(dialog.map.view, pixel)
    tip = dialog.map.view.getPlotItem().getViewBox().toolTip()
    assert tip.startswith("gain = 700, h = 0.002\nstatus: ok\nmax |δ| (m): ")
    before = len(window.model.runs)
    qtbot.mouseClick(dialog.map.view.viewport(), Qt.MouseButton.LeftButton, pos=pixel)
    assert len(window.model.runs) == before + 1
    opened = window.model.runs[before]
    assert opened.record.parameters.gain == 700.0 and opened.record.parameters.h == 0.002
    assert window.model.selection.numbers == (opened.number,)
    assert "gain = 700, h = 0.002" in window.statusBar().currentMessage()
    # A failed cell opens too (its samples up to the failure); outside the cells nothing happens.
    qtbot.mouseClick(dialog.map.view.viewport(), Qt.MouseButton.LeftButton, pos=dialog.map.cell_pixel(15))
    assert window.model.runs[before + 1].result.status == "UNSTABLE_INTEGRATION_ERROR"
    box = dialog.map.view.getPlotItem().getViewBox()
    outside = dialog.map.view.mapFromScene(box.mapViewToScene(QPointF(-0.6, 1.0)))  # left of the cells: the axis
    assert dialog.map.view.viewport().rect().contains(outside)
    qtbot.mouseClick(dialog.map.view.viewport(), Qt.MouseButton.LeftButton, pos=outside)
    assert len(window.model.runs) == before + 2


def test_cells_are_drawn_as_their_steps_come(make_window, qtbot):
    window = make_window(SteppingClock(0.05))
    choose(window.controls.solver_combo, Solver.EULER)
    dialog = open_study_dialog(window, qtbot)
    type_grid(qtbot, dialog, count="40", second_count="30")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    work = window.studies.work
    assert work is not None and dialog.views.currentWidget() is dialog.map
    coloured = []
    for _ in range(3):
        work.step()
        cells = dialog.map.cells
        coloured.append(int(np.isfinite(cells.image).sum() + (cells.overlay[..., 3] > 0).sum()))
        assert coloured[-1] == len(work.summaries)
    assert 0 < coloured[0] < coloured[-1] < 1200
    qtbot.mouseClick(dialog.cancel_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: window.studies.work is None, timeout=5_000)


def test_a_map_is_saved_in_the_session_and_replayed(make_window, qtbot, monkeypatch, tmp_path):
    window = make_window()
    run_grid(window, qtbot)
    record = window.files.shelf.latest
    fresh = reopened(window, make_window, qtbot, monkeypatch, tmp_path / "map.json")
    assert fresh.files.shelf.latest == record
    assert "Replayed 1 study of map.json: each reproduced its saved summaries" in fresh.statusBar().currentMessage()
    dialog = open_study_dialog(fresh, qtbot)
    assert dialog.views.currentWidget() is dialog.map
    assert np.array_equal(dialog.map.overlay.image, window.studies.dialog.map.overlay.image)
    assert (dialog.second_parameter, dialog.second_from_edit.text(), dialog.second_count_edit.text()) == (
        "h",
        "0.001",
        "4",
    )
