"""A grid study's map without Qt: the cells' figures, the failed and figure-less cells' colours, ticks, cells hit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.model.studies import decade_text, status_colour
from app.model.study_map import NO_FIGURE_COLOUR, axis_ticks, cell_at, log_ticks, map_cells, rgba
from core.session import RunRecord
from core.study import Study, StudyRecord
from core.summary import RunSummary
from core.vocabulary import RunStatus

BASE = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0, 0.1, l1=1, l2=0.8, vmax=1, h=0.01)


def line(status: RunStatus, figure: float) -> RunSummary:
    return RunSummary(status, 11, 0.1, figure, figure, figure, figure, figure)


def test_cells_hold_their_figure_or_their_failure_colour() -> None:
    study = Study(BASE, "gain", (1.0, 2.0, 3.0), None, "vmax", (1.0, 2.0))
    summaries = (
        line(RunStatus.OK, 1e-6),
        line(RunStatus.OK, 1e-3),
        line(RunStatus.UNSTABLE_INTEGRATION_ERROR, 5.0),
        line(RunStatus.OK, math.nan),  # ran, but has no settling time
    )  # the last two cells not run yet
    cells = map_cells(StudyRecord(study, summaries), "settling_time")
    assert cells.log and cells.image.shape == (3, 2)
    assert cells.image[0, 0] == -6.0 and cells.image[0, 1] == -3.0 and cells.levels == (-6.0, -3.0)
    assert np.isnan(cells.image[1:]).all()
    assert tuple(cells.overlay[1, 0]) == rgba(status_colour(RunStatus.UNSTABLE_INTEGRATION_ERROR))
    assert tuple(cells.overlay[1, 1]) == rgba(NO_FIGURE_COLOUR) and cells.no_figure == 1
    assert cells.overlay[0, :, 3].tolist() == [0, 0] and cells.overlay[2, :, 3].tolist() == [0, 0]
    assert cells.failed == {RunStatus.UNSTABLE_INTEGRATION_ERROR: 1}
    within = map_cells(StudyRecord(study, (line(RunStatus.OK, 2.0), line(RunStatus.OK, 3.0))), "max_error")
    assert not within.log and within.image[0].tolist() == [2.0, 3.0]
    alone = map_cells(StudyRecord(study, (line(RunStatus.OK, 2.0),)), "max_error")
    assert alone.levels == (1.5, 2.5)  # one figure: the middle of the colours
    assert map_cells(StudyRecord(study), "max_error").levels == (0.0, 1.0)


def test_ticks_are_few_and_points_find_their_cell() -> None:
    assert axis_ticks((0.5,)) == [(0.0, "0.5")]
    listed = axis_ticks(tuple(float(k * k) for k in range(40)))  # not evenly spaced: at cells, ends included
    assert len(listed) == 7 and listed[0] == (0.0, "0") and listed[-1] == (39.0, "1521")
    ranged = axis_ticks(tuple(np.linspace(0.0005, 0.005, 30)))  # evenly spaced: round numbers between cells
    assert [text for _, text in ranged] == ["0.001", "0.002", "0.003", "0.004", "0.005"]
    assert [position for position, _ in ranged] == pytest.approx([29 * k / 9 for k in (1, 3, 5, 7, 9)])
    study = Study(BASE, "gain", (1.0, 2.0, 3.0), None, "vmax", (1.0, 2.0))
    assert cell_at(study, 0.0, 0.0) == 0 and cell_at(study, 2.49, 1.2) == 5 and cell_at(study, 1.0, -0.4) == 2
    assert cell_at(study, -0.6, 0.0) is None and cell_at(study, 2.6, 0.0) is None and cell_at(study, 0.0, 1.5) is None


def test_log_labels_are_1_2_and_5_times_a_power_of_ten() -> None:
    assert [decade_text(value) for value in (0.002, 0.003, 50.0, 100.0, 0.0, math.inf)] == [
        "0.002",
        "",
        "50",
        "100",
        "",
        "",
    ]
    assert log_ticks(-3.0, -1.5) == [
        (-3.0, "0.001"), (-2.69897, "0.002"), (-2.30103, "0.005"), (-2.0, "0.01"), (-1.69897, "0.02")
    ]  # fmt: skip
    assert [text for _, text in log_ticks(-6.2, -1.0)] == ["1e-06", "1e-05", "0.0001", "0.001", "0.01", "0.1"]
    assert log_ticks(-2.45, -2.4) == [(-2.45, "0.00355"), (-2.4, "0.00398")]  # none inside: the ends
