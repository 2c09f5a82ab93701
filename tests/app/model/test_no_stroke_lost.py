"""No drawn stroke is ever lost (no Qt): a start pose is checked before Run, a stroke that cannot run is a row with its
error, every error of a Run is told, Undo takes back what Run did, a Stop keeps the strokes it did not run."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from app.model import WindowModel
from app.model.edits import Edit, Edits, StrokesRun
from app.model.parameters import Parameters
from app.model.session_mapping import restored_run
from app.model.start_choice import StartChoice, StartKind
from app.model.stroke_check import Start, check_stroke
from core import Arm, Mode, PlotMode, RunStatus, SimulationError
from core.session import replay_run
from core.start import StartPose
from tests.app.model.helpers import finish_running, stroke

# The start, off the path by (0.45, -0.55) m; the arm is the panel's, l1 = 1, l2 = 0.8 (ring 0.2 < r < 1.8).
OFFSET = StartChoice(StartKind.OFFSET, offset=("0.45", "-0.55"))
DRAWN = replace(Parameters(), plot_mode=PlotMode.NONE, mode=Mode.DRAWN, start=OFFSET)
FIRST = RunStatus.FIRST_POINT_NOT_REACHABLE_ERROR


def line(x0: float, y0: float, dx: float, dy: float, points: int = 10) -> list[tuple[float, float]]:
    return [(x0 + dx * k, y0 + dy * k) for k in range(points)]


# Started at (1.3, 0), the offset puts the tip at (1.75, -0.55), r = 1.83: outside the ring.
OUT = line(1.3, 0.0, 0.0, 0.02)
# Started at (0, 1): the tip at (0.45, 0.45), inside.
INSIDE = line(0.0, 1.0, 0.02, 0.0)
# Started at (1, -0.9): the tip at (1.45, -1.45), r = 2.05.
OUT_TOO = line(1.0, -0.9, 0.0, 0.02)


def drawn(parameters: Parameters, *strokes: list[tuple[float, float]]) -> tuple[WindowModel, list[SimulationError]]:
    """A model in Draw then simulate with these strokes drawn (each pressed inside the ring), and the errors it tells."""
    model = WindowModel(parameters)
    errors: list[SimulationError] = []
    model.error.connect(errors.append)
    for points in strokes:
        assert model.press(0.0, *points[0])
        model.released(stroke(points))
    return model, errors


def test_the_check_before_run_names_a_start_outside_the_ring():
    """The note says where the tip was asked to start; a smaller offset, or the default start, is fine."""
    model, _ = drawn(DRAWN, OUT, INSIDE)
    out, inside = model.pending.checks
    assert out is not None and inside is not None
    assert out.violation is not None and out.violation.code is FIRST and out.violation.index == 0
    assert (out.violation.x, out.violation.y) == (OUT[0][0], OUT[0][1])  # marked on the stroke, at its start
    assert out.refused_start == pytest.approx((1.75, -0.55))
    assert out.note == (
        "starts at (1.75, -0.55), outside the ring (offset (0.45, -0.55) m from the first point) — Run will stop at "
        "t = 0.00 s with FIRST_POINT_NOT_REACHABLE_ERROR"
    )
    assert inside.ok and inside.refused_start is None and inside.note == ""
    # Checked again when the start changes: a smaller offset is fine.
    model.set_parameters(replace(DRAWN, start=StartChoice(StartKind.OFFSET, offset=("0.05", "-0.03"))))
    assert all(check is not None and check.ok for check in model.pending.checks)
    model.set_parameters(replace(DRAWN, start=StartChoice()))
    assert all(check is not None and check.ok for check in model.pending.checks)


def test_a_singular_start_pose_is_named_too():
    """A path whose own first point is outside the ring stops there first, whatever the start, as a run does."""
    arm = Arm(1.0, 0.8)
    t, x, y = np.arange(10) * 0.1, np.full(10, 1.2), np.linspace(0.0, 0.18, 10)
    singular = check_stroke(t, x, y, arm, 1.0, 0.001, start=Start(StartPose(q=(0.3, 0.0))))
    assert singular.violation is not None and singular.violation.code is RunStatus.SINGULAR_CONFIGURATION_ERROR
    assert singular.refused_start == pytest.approx((1.8 * np.cos(0.3), 1.8 * np.sin(0.3)))
    assert singular.note.startswith("starts at a singular pose at (1.72, 0.53) (joint angles (q1, q2) = (0.3, 0) rad)")
    # A path whose own first point is outside the ring stops there, whatever the start: as a run does.
    outside = check_stroke(t, x + 1.0, y, arm, 1.0, 0.001, start=Start(StartPose(offset=(0.45, -0.55))))
    assert outside.violation is not None and outside.violation.code is FIRST and outside.refused_start is None


def test_strokes_that_cannot_run_are_rows_named_in_one_message():
    """Every stroke becomes a row with its record, the empty ones drawn with their strokes as paths."""
    model, errors = drawn(DRAWN, OUT, INSIDE, OUT_TOO)
    model.run()
    finish_running(model)
    assert [run.result.status for run in model.runs] == [FIRST, RunStatus.OK, FIRST]
    assert [len(run.result) for run in model.runs][::2] == [0, 0]
    # The rows that could not start keep their strokes as the path they are drawn with.
    path_x, path_y = model.runs[0].path
    assert np.all(path_x == OUT[0][0]) and (path_y[0], path_y[-1]) == pytest.approx((OUT[0][1], OUT[-1][1]))
    assert model.selection.numbers == (1, 2, 3) and len(model.pending) == 0
    # In focus (the time plots, the scrub bar): the last run with samples, not an empty row.
    assert model.selection.focus == 2
    told = errors[-1]
    assert told.code == FIRST
    assert told.message.startswith(
        "2 of 3 strokes could not run to the end: stroke 1 (run 1) FIRST_POINT_NOT_REACHABLE_ERROR: The start point "
        "(1.75, -0.55), offset (0.45, -0.55) m from the first point (1.3, 0), is outside the reachable ring"
    )
    assert "; stroke 3 (run 3) FIRST_POINT_NOT_REACHABLE_ERROR: The start point (1.45, -1.45)" in told.message
    assert "stroke 2" not in told.message
    # Each row is saved with its record: a session opened again brings the empty rows back, as they were.
    for run in model.runs:
        assert run.record is not None
        replayed = replay_run(run.record)
        assert restored_run(run.record, replayed) is not None and len(replayed) == len(run.result)


def test_a_stroke_that_makes_no_reference_is_a_row_told_once():
    """An empty ARG_ERROR row, its one error told once."""
    # At h = 1e-7 a 2 s stroke would be 20,000,000 samples: no reference can be made of it.
    model, errors = drawn(replace(DRAWN, h=1e-7, start=StartChoice()), line(1.2, 0.0, 0.0, 0.001, 21))
    assert model.pending.checks == [None]
    model.run()
    finish_running(model)
    assert [(run.result.status, len(run.result)) for run in model.runs] == [(RunStatus.ARG_ERROR, 0)]
    assert [error.code for error in errors] == [RunStatus.ARG_ERROR]
    assert model.runs[0].result.h == 1e-7 and model.runs[0].result.mode == Mode.DRAWN


def edits_of(model: WindowModel) -> list[Edit]:
    made: list[Edit] = []
    Edits(model).made.connect(made.append)
    return made


def test_undoing_a_run_puts_its_very_strokes_back():
    """The runs it made go, the strokes come back with their checks, and redo brings the very same runs back."""
    model, _ = drawn(DRAWN, OUT, INSIDE)
    made = edits_of(model)
    strokes = tuple(model.pending)
    model.run()
    finish_running(model)
    edit = made[-1]
    assert isinstance(edit, StrokesRun) and edit.text == "Run 2 strokes"
    runs = list(model.runs)
    edit.undo()
    assert len(model.runs) == 0 and tuple(model.pending) == strokes and model.selection.numbers == ()
    assert model.pending.checks[0] is not None and model.pending.checks[0].violation is not None
    edit.redo()
    assert list(model.runs) == runs and len(model.pending) == 0 and model.selection.numbers == (1, 2)
    assert model.runs.next_number == 3


def test_stop_puts_back_the_strokes_it_did_not_run():
    """Pending again with their checks; undo then takes back only the stroke that ran."""
    model, _ = drawn(replace(DRAWN, start=StartChoice()), INSIDE, OUT, OUT_TOO)
    made = edits_of(model)
    strokes = tuple(model.pending)
    model.run()
    job = model.running.job
    assert model.stop()
    model.run_ended(job.stop(0.0), None)
    assert [run.result.status for run in model.runs] == [RunStatus.STOPPED]
    assert tuple(model.pending) == strokes[1:]  # the very strokes not run, pending again with their checks
    assert all(check is not None for check in model.pending.checks)
    edit = made[-1]
    assert edit.text == "Run 1 stroke"
    edit.undo()
    assert len(model.runs) == 0 and tuple(model.pending) == strokes
    edit.redo()
    assert len(model.runs) == 1 and tuple(model.pending) == strokes[1:]
